// The GPIO trigger source on real kernel GPIO lines: gpio-sim chips inside the test VM (tests/vm,
// group gpio). Each test makes its own chip through configfs. What gpio-sim can and cannot do
// decides how read-back is tested: it cannot wire an output to an input, so a "mirror" thread
// watches the output's sysfs value and drives the input's pull file when it sees a pulse; the
// kernel stamps those input edges, and the source must match them to its pulses. Timing inside
// the emulated VM is coarse and slow: counts are checked exactly where they are accounted
// (events + gaps = pulses, matched + spurious = edges driven) and only within wide bands where
// they depend on how fast the VM ran; figures are printed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "dartcatch/drivers/trigger/gpio_trigger.hpp"
#include "gpio/gpio_sim_chip.hpp"

namespace dt = dartcatch::trigger;

namespace {

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Lines: 0 "trig" (output), 1 "trig_in" (read-back input), 2 unnamed, 3 "spare".
std::unique_ptr<dcvm::GpioSimChip> make_chip(const std::string& tag) {
  return std::make_unique<dcvm::GpioSimChip>("dc-" + tag, "dc-" + tag, std::vector<std::string>{"trig", "trig_in", "", "spare"});
}

dt::GpioTriggerConfig config_for(const dcvm::GpioSimChip& chip, bool read_back) {
  dt::GpioTriggerConfig c;
  c.chip = chip.chip_name();
  c.output_line = "trig";
  if (read_back) c.input_line = "trig_in";
  return c;
}

std::unique_ptr<dt::TriggerSource> open_or_die(const dt::GpioTriggerConfig& c) {
  auto s = dt::open_gpio_trigger(c);
  if (!s) throw std::runtime_error(s.error().message);
  return std::move(*s);
}

// Polls events until the source has stopped by itself (settings.count) and nothing is left.
std::vector<dt::TriggerEvent> collect_until_stopped(dt::TriggerSource& source, std::chrono::seconds limit) {
  std::vector<dt::TriggerEvent> events;
  const auto end = std::chrono::steady_clock::now() + limit;
  dt::TriggerEvent e;
  for (;;) {
    while (source.poll_event(e)) events.push_back(e);
    if (source.status().state != dt::TriggerState::running) {
      while (source.poll_event(e)) events.push_back(e);
      return events;
    }
    if (std::chrono::steady_clock::now() > end) {
      ADD_FAILURE() << "the source did not stop by itself within " << limit.count() << " s";
      return events;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Reads a sysfs value file again and again from its own thread.
class LevelReader {
 public:
  explicit LevelReader(const std::string& path) : fd_(open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    if (fd_ < 0) throw std::runtime_error("open " + path);
  }
  ~LevelReader() { close(fd_); }
  int level() const {
    char c[4] = {};
    return pread(fd_, c, sizeof c, 0) > 0 && c[0] == '1' ? 1 : 0;
  }

 private:
  int fd_;
};

const dt::GpioLineInfo* find_line(const std::vector<dt::GpioChipInfo>& chips, const std::string& chip, int offset) {
  for (const auto& c : chips)
    if (c.name == chip)
      for (const auto& l : c.lines)
        if (l.offset == offset) return &l;
  return nullptr;
}

TEST(VmGpio, ListShowsTheSimulatedChipWithLineNamesAndConsumers) {
  const auto chip = make_chip("list");
  const dcvm::LineHolder holder(chip->dev_path(), 3, "other-program", true);
  const auto chips = dt::list_gpio_chips();
  ASSERT_TRUE(chips.has_value()) << chips.error().message;
  const dt::GpioChipInfo* info = nullptr;
  for (const auto& c : *chips)
    if (c.name == chip->chip_name()) info = &c;
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->path, chip->dev_path());
  EXPECT_EQ(info->label, "dc-list");
  ASSERT_EQ(info->lines.size(), 4U);
  EXPECT_EQ(info->lines[0].name, "trig");
  EXPECT_EQ(info->lines[1].name, "trig_in");
  EXPECT_EQ(info->lines[2].name, "");
  EXPECT_FALSE(info->lines[0].used);
  EXPECT_TRUE(info->lines[3].used);
  EXPECT_TRUE(info->lines[3].output);
  EXPECT_EQ(info->lines[3].consumer, "other-program");
}

TEST(VmGpio, MissingChipAndMissingLinesAreErrorsNamingThem) {
  const auto chip = make_chip("missing");
  dt::GpioTriggerConfig c = config_for(*chip, false);
  c.chip = "gpiochip97";
  auto r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  std::printf("missing chip: %s\n", r.error().message.c_str());
  EXPECT_TRUE(contains(r.error().message, "/dev/gpiochip97 does not exist")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, chip->chip_name() + " [dc-missing]")) << r.error().message;  // the chips present

  c.chip = "dc-no-such-label";
  r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "'dc-no-such-label'")) << r.error().message;

  c.chip = "dc-missing";  // by label: found
  c.output_line = "nope";
  r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  std::printf("missing line: %s\n", r.error().message.c_str());
  EXPECT_TRUE(contains(r.error().message, "output_line: no line named 'nope' on " + chip->chip_name() + " [dc-missing]")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "trig, trig_in, spare")) << r.error().message;

  c.output_line = "9";
  r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "offset 9 is not on " + chip->chip_name())) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "4 lines (0-3)")) << r.error().message;

  c.output_line = "0";
  c.input_line = "trig";  // the same line by name
  r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "is the output line itself")) << r.error().message;

  c.input_line = "2";  // by offset, unnamed: fine
  r = dt::open_gpio_trigger(c);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_EQ((*r)->name(), "gpio " + chip->chip_name() + ":0 read-back 2");
}

TEST(VmGpio, LineInUseIsAnErrorNamingItsConsumer) {
  const auto chip = make_chip("busy");
  auto source = open_or_die(config_for(*chip, true));
  {
    const dcvm::LineHolder holder(chip->dev_path(), 0, "other-program", true);
    const auto r = source->start(dt::TriggerSettings{});
    ASSERT_FALSE(r.has_value());
    std::printf("busy output: %s\n", r.error().message.c_str());
    EXPECT_TRUE(contains(r.error().message, chip->chip_name() + " [dc-busy] line 0 'trig' is in use by 'other-program' (as an output)"))
        << r.error().message;
  }
  {
    const dcvm::LineHolder holder(chip->dev_path(), 1, "edge-watcher", false);
    const auto r = source->start(dt::TriggerSettings{});
    ASSERT_FALSE(r.has_value());
    EXPECT_TRUE(contains(r.error().message, "line 1 'trig_in' is in use by 'edge-watcher' (as an input)")) << r.error().message;
    // The output requested before the input was refused is free again.
    const auto chips = dt::list_gpio_chips();
    ASSERT_TRUE(chips.has_value());
    ASSERT_NE(find_line(*chips, chip->chip_name(), 0), nullptr);
    EXPECT_FALSE(find_line(*chips, chip->chip_name(), 0)->used);
  }
  // Two trigger sources on one line: the second names the first's consumer.
  ASSERT_TRUE(source->start(dt::TriggerSettings{}).has_value());
  dt::GpioTriggerConfig second = config_for(*chip, false);
  second.consumer = "second-trigger";
  auto other = open_or_die(second);
  const auto r = other->start(dt::TriggerSettings{});
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "in use by 'dartcatch'")) << r.error().message;
  const auto again = source->start(dt::TriggerSettings{});
  ASSERT_FALSE(again.has_value());
  EXPECT_TRUE(contains(again.error().message, "already running")) << again.error().message;
  source->stop();
}

TEST(VmGpio, BadSettingsAreRefusedBeforeAnyLineIsTaken) {
  const auto chip = make_chip("settings");
  dt::GpioTriggerConfig c = config_for(*chip, false);
  auto source = open_or_die(c);
  dt::TriggerSettings s;
  s.outputs[1].enabled = true;
  auto r = source->start(s);
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "gpio " + chip->chip_name() + ":trig: trigger output 1 is enabled")) << r.error().message;
  s = {};
  s.pulse_width_ns = 20'000'000;  // longer than the 10 ms period
  r = source->start(s);
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "pulse width")) << r.error().message;
  c.cpus = {5000};
  auto pinned = open_or_die(c);
  r = pinned->start(dt::TriggerSettings{});
  ASSERT_FALSE(r.has_value());
  EXPECT_TRUE(contains(r.error().message, "CPU 5000 is out of range")) << r.error().message;
  const auto chips = dt::list_gpio_chips();
  ASSERT_TRUE(chips.has_value());
  ASSERT_NE(find_line(*chips, chip->chip_name(), 0), nullptr);
  EXPECT_FALSE(find_line(*chips, chip->chip_name(), 0)->used);
}

// 100 Hz, 5 ms pulses, 50 of them (0.5 s), sampled through gpio-sim's value file.
TEST(VmGpio, OutputTogglesAtTheConfiguredRate) {
  const auto chip = make_chip("rate");
  dt::GpioTriggerConfig c = config_for(*chip, false);
  c.priority = 10;  // root in the VM: permitted, so no warning
  c.cpus = {0};
  auto source = open_or_die(c);
  dt::TriggerSettings s;
  s.rate_hz = 100.0;
  s.pulse_width_ns = 5'000'000;
  s.count = 50;

  const LevelReader out(chip->value_file(0));
  std::atomic<bool> sampling{true};
  std::uint64_t samples = 0, highs = 0, rises = 0;
  std::thread sampler([&] {
    int previous = out.level();
    while (sampling.load()) {
      const int v = out.level();
      ++samples;
      highs += static_cast<unsigned>(v);
      if (v == 1 && previous == 0) ++rises;
      previous = v;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  const std::int64_t t0 = mono_ns();
  const auto started = source->start(s);
  ASSERT_TRUE(started.has_value()) << started.error().message;
  auto& gpio = dynamic_cast<dt::GpioTrigger&>(*source);
  const std::vector<std::string> warnings = gpio.take_warnings();
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  const std::vector<dt::TriggerEvent> events = collect_until_stopped(*source, std::chrono::seconds(30));
  const std::int64_t t1 = mono_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  sampling.store(false);
  sampler.join();
  const dt::TriggerStatus st = source->status();
  std::printf("DCVM FIGURE gpio 100 Hz x50: %zu events in %.3f s, %llu late, %llu gaps; sampler saw %llu rises in %llu samples (%llu high)\n",
              events.size(), static_cast<double>(t1 - t0) * 1e-9, static_cast<unsigned long long>(st.counters.late_pulses),
              static_cast<unsigned long long>(st.counters.sequence_gaps), static_cast<unsigned long long>(rises),
              static_cast<unsigned long long>(samples), static_cast<unsigned long long>(highs));

  EXPECT_EQ(st.state, dt::TriggerState::stopped);
  EXPECT_EQ(events.size() + st.counters.sequence_gaps, 50U);  // every slot: an event or a counted gap
  EXPECT_EQ(st.counters.events, events.size());
  EXPECT_EQ(st.counters.overflow_dropped, 0U);
  ASSERT_FALSE(events.empty());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].quality, dt::TimestampQuality::scheduled);
    EXPECT_EQ(events[i].source, dt::TriggerSourceKind::gpio);
    if (i > 0) {
      EXPECT_GT(events[i].sequence, events[i - 1].sequence);
    }
    EXPECT_LT(events[i].sequence, 50);
  }
  // No drift: on-time pulses sit on the 10 ms grid (rounding: 1 ns). A late pulse carries the
  // time it was really made, after its place on the grid; so may the pulse right after a late
  // one (event times must increase). The grid's origin: the smallest offset of any event.
  std::int64_t origin = events.front().host_ns - events.front().sequence * 10'000'000;
  for (const auto& e : events) origin = std::min(origin, e.host_ns - e.sequence * 10'000'000);
  std::uint64_t on_grid = 0, off_grid = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const dt::TriggerEvent& e = events[i];
    const std::int64_t off = e.host_ns - (origin + e.sequence * 10'000'000);
    if (i > 0) {
      EXPECT_GT(e.host_ns, events[i - 1].host_ns) << "sequence " << e.sequence;
    }
    (off <= 1 ? on_grid : off_grid) += 1;
  }
  EXPECT_GE(off_grid, st.counters.late_pulses);
  EXPECT_LE(off_grid, 2 * st.counters.late_pulses);
  EXPECT_GT(on_grid, 0U);
  // The line really toggled: between a fifth of the pulses and all of them were seen rising
  // (a sample can miss a pulse, never see one that was not made), and it ends low.
  EXPECT_GE(rises, 10U);
  EXPECT_LE(rises, 50U);
  EXPECT_GT(highs, 0U);
  EXPECT_LT(highs, samples);
  EXPECT_EQ(out.level(), 0);
  source->stop();
}

TEST(VmGpio, StopEndsAnOpenEndedRunReleasesTheLinesAndStartWorksAgain) {
  const auto chip = make_chip("restart");
  auto source = open_or_die(config_for(*chip, true));
  dt::TriggerSettings s;
  s.rate_hz = 0.5;  // a 2 s period: stop() must not wait for it
  s.pulse_width_ns = 1'000'000'000;
  for (int run = 0; run < 2; ++run) {
    ASSERT_TRUE(source->start(s).has_value()) << "run " << run;
    EXPECT_EQ(source->status().state, dt::TriggerState::running);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(dcvm::read_text(chip->value_file(0)), "1");  // inside the first, 1 s long pulse
    const std::int64_t t = mono_ns();
    source->stop();
    const double stop_s = static_cast<double>(mono_ns() - t) * 1e-9;
    std::printf("DCVM FIGURE gpio stop() in the middle of a 1 s pulse took %.3f s\n", stop_s);
    EXPECT_LT(stop_s, 1.0);  // woken by stop(), not by the end of the pulse
    EXPECT_EQ(source->status().state, dt::TriggerState::stopped);
    const auto chips = dt::list_gpio_chips();
    ASSERT_TRUE(chips.has_value());
    ASSERT_NE(find_line(*chips, chip->chip_name(), 1), nullptr);
    EXPECT_FALSE(find_line(*chips, chip->chip_name(), 0)->used) << "run " << run;
    EXPECT_FALSE(find_line(*chips, chip->chip_name(), 1)->used) << "run " << run;
  }
  // Someone else can take the lines now.
  const dcvm::LineHolder holder(chip->dev_path(), 0, "next-owner", true);
}

// Drives the read-back input from the output's sysfs value: on each rise it sees, `edges` pulls
// of the input (a pull-up, then a pull-down), and none for every `skip_every`-th rise.
class Mirror {
 public:
  Mirror(const dcvm::GpioSimChip& chip, int edges, int skip_every)
      : out_(chip.value_file(0)), pull_(open(chip.pull_file(1).c_str(), O_WRONLY | O_CLOEXEC)), edges_(edges), skip_every_(skip_every) {
    if (pull_ < 0) throw std::runtime_error("open " + chip.pull_file(1));
    thread_ = std::thread([this] { run(); });
  }
  ~Mirror() {
    stop();
    close(pull_);
  }
  void stop() {
    running_.store(false);
    if (thread_.joinable()) thread_.join();
  }
  struct Write {
    std::int64_t before, after;
  };
  std::vector<Write> rising_writes;  // after stop()
  int rises_seen = 0;

 private:
  void pull(const char* what) {
    if (pwrite(pull_, what, std::strlen(what), 0) < 0) ADD_FAILURE() << "writing " << what << ": " << std::strerror(errno);
  }
  void run() {
    int previous = out_.level();
    while (running_.load()) {
      const int v = out_.level();
      if (v == 1 && previous == 0) {
        ++rises_seen;
        if (skip_every_ == 0 || rises_seen % skip_every_ != 0) {
          for (int i = 0; i < edges_; ++i) {
            // gpio-sim drops an edge that comes while the previous one's IRQ thread has the
            // simulated IRQ masked (IRQF_ONESHOT): seen with back-to-back writes. 5 ms apart
            // keeps both in the pulse's 25 ms window and lets the kernel take each.
            if (i > 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
            const std::int64_t before = mono_ns();
            pull("pull-up");
            rising_writes.push_back({before, mono_ns()});
            pull("pull-down");
          }
        }
      }
      previous = v;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  LevelReader out_;
  int pull_;
  int edges_;
  int skip_every_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

dt::TriggerSettings read_back_settings(std::uint64_t count) {
  dt::TriggerSettings s;
  s.rate_hz = 20.0;  // 50 ms period: the mirror has 25 ms to answer a pulse
  s.pulse_width_ns = 10'000'000;
  s.count = count;
  return s;
}

TEST(VmGpio, ReadBackTakesTheKernelsMonotonicEdgeTimestamps) {
  const auto chip = make_chip("readback");
  auto source = open_or_die(config_for(*chip, true));
  Mirror mirror(*chip, 1, 0);
  ASSERT_TRUE(source->start(read_back_settings(20)).has_value());
  const std::vector<dt::TriggerEvent> events = collect_until_stopped(*source, std::chrono::seconds(30));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  mirror.stop();
  const dt::TriggerStatus st = source->status();
  // Each event's time is the kernel's stamp of one of the mirror's pull-up writes: it falls
  // within that write (CLOCK_MONOTONIC, the clock the events promise; CLOCK_REALTIME would be
  // decades away). Allow 20 ms after the write for the emulated IRQ work to run.
  std::size_t inside_write = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const dt::TriggerEvent& e = events[i];
    EXPECT_EQ(e.quality, dt::TimestampQuality::measured_edge);
    EXPECT_GT(e.uncertainty_ns, 0);
    if (i > 0) {
      EXPECT_GT(e.sequence, events[i - 1].sequence);
      EXPECT_GT(e.host_ns, events[i - 1].host_ns);
    }
    EXPECT_LT(e.sequence, 20);
    const auto w = std::find_if(mirror.rising_writes.begin(), mirror.rising_writes.end(),
                                [&](const Mirror::Write& m) { return e.host_ns >= m.before && e.host_ns <= m.after + 20'000'000; });
    EXPECT_NE(w, mirror.rising_writes.end()) << "event " << e.sequence << " at " << e.host_ns << " ns is no edge the test drove";
    if (w != mirror.rising_writes.end() && e.host_ns <= w->after) ++inside_write;
  }
  std::printf("DCVM FIGURE gpio read-back 20 Hz x20: mirror saw %d rises, drove %zu edges; %zu events (%zu stamped inside the write), "
              "%llu gaps, %llu spurious, %llu late\n",
              mirror.rises_seen, mirror.rising_writes.size(), events.size(), inside_write,
              static_cast<unsigned long long>(st.counters.sequence_gaps), static_cast<unsigned long long>(st.counters.spurious_edges),
              static_cast<unsigned long long>(st.counters.late_pulses));
  EXPECT_EQ(events.size() + st.counters.sequence_gaps, 20U);                      // every pulse accounted for
  EXPECT_EQ(events.size() + st.counters.spurious_edges, mirror.rising_writes.size());  // every edge driven accounted for
  EXPECT_GE(events.size(), 5U);  // the mirror answers most pulses in time even under emulation
}

TEST(VmGpio, ExtraAndMissingEdgesAreCountedNotMisSequenced) {
  const auto chip = make_chip("extra");
  auto source = open_or_die(config_for(*chip, true));
  Mirror mirror(*chip, 2, 3);  // two edges per pulse; nothing for every third pulse it sees
  ASSERT_TRUE(source->start(read_back_settings(20)).has_value());
  const std::vector<dt::TriggerEvent> events = collect_until_stopped(*source, std::chrono::seconds(30));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  mirror.stop();
  const dt::TriggerStatus st = source->status();
  std::printf("DCVM FIGURE gpio extra/missing edges: mirror saw %d rises, drove %zu edges; %zu events, %llu gaps, %llu spurious\n",
              mirror.rises_seen, mirror.rising_writes.size(), events.size(), static_cast<unsigned long long>(st.counters.sequence_gaps),
              static_cast<unsigned long long>(st.counters.spurious_edges));
  for (std::size_t i = 1; i < events.size(); ++i) EXPECT_GT(events[i].sequence, events[i - 1].sequence);
  EXPECT_EQ(events.size() + st.counters.sequence_gaps, 20U);
  EXPECT_EQ(events.size() + st.counters.spurious_edges, mirror.rising_writes.size());
  EXPECT_GE(st.counters.spurious_edges, events.size());  // each matched edge came with a second one
  if (mirror.rises_seen >= 3) {
    EXPECT_GE(st.counters.sequence_gaps, 1U);
  }
  ASSERT_FALSE(mirror.rising_writes.empty());
  EXPECT_GE(st.counters.spurious_edges, 1U);
}

TEST(VmGpio, ReadBackWithNoEdgesGivesNoEventsAndCountsEveryPulseMissing) {
  const auto chip = make_chip("noedge");
  auto source = open_or_die(config_for(*chip, true));
  dt::TriggerSettings s = read_back_settings(10);
  s.rate_hz = 50.0;
  ASSERT_TRUE(source->start(s).has_value());
  const std::vector<dt::TriggerEvent> events = collect_until_stopped(*source, std::chrono::seconds(30));
  const dt::TriggerStatus st = source->status();
  EXPECT_TRUE(events.empty());
  EXPECT_EQ(st.counters.sequence_gaps, 10U);
  EXPECT_EQ(st.counters.spurious_edges, 0U);
  // An edge while the source runs but no pulse is near is spurious, not an event.
  s.count = 0;
  s.rate_hz = 0.5;
  s.pulse_width_ns = 100'000'000;
  ASSERT_TRUE(source->start(s).has_value());
  std::this_thread::sleep_for(std::chrono::milliseconds(1'300));  // past the first pulse's 1 s window
  dcvm::write_text(chip->pull_file(1), "pull-up");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  source->stop();
  dt::TriggerEvent e;
  EXPECT_FALSE(source->poll_event(e));
  EXPECT_EQ(source->status().counters.spurious_edges, 1U);
}

}  // namespace
