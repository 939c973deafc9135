// bench_detector: per stereo pair, on the same simulator frames in one run, the reference
// detector, the fast detector at every kernel level on full frames and on 128x128 ROI windows,
// an OpenCV 4.6 single-thread pipeline of the same algorithm and the memory floor (reading
// every byte). The input is cold: each timed sample starts with the pair flushed from the
// caches, as a frame that a camera has just written. Prints a table, the ratios and the goals
// of issue 4; exits non-zero only on errors (bad arguments, detectors that disagree).
// Usage: bench_detector [--json FILE] [--frames N] [--seconds-per-case S]
#include <sched.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bench_frames.hpp"
#include "dartcatch/rt/detector/fast_detector.hpp"
#include "dartcatch/rt/detector/kernel_level.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"
#include "memory_floor.hpp"
#include "opencv_pipeline.hpp"

namespace {

using namespace dartcatch;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxSamples = 200'000;

struct Options {
  std::string json_path;
  int frames = 16;
  double seconds_per_case = 1.5;
};

void print_usage(std::FILE* to, const char* argv0) {
  std::fprintf(to,
               "usage: %s [--json FILE] [--frames N] [--seconds-per-case S]\n"
               "  --json FILE            also write the results as JSON\n"
               "  --frames N             stereo pairs to render (1..256, default 16)\n"
               "  --seconds-per-case S   time budget of each case (0 < S <= 30, default 1.5)\n",
               argv0);
}

template <class T>
bool parse_number(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end;
}

// nullopt: exit with the returned code (usage error 2, --help 0).
std::optional<Options> parse_options(int argc, char** argv, int& exit_code) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      print_usage(stdout, argv[0]);
      exit_code = 0;
      return std::nullopt;
    }
    const bool takes_value = arg == "--json" || arg == "--frames" || arg == "--seconds-per-case";
    if (!takes_value) {
      std::fprintf(stderr, "bench_detector: unknown option '%s'\n", argv[i]);
    } else if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_detector: %s needs a value\n", argv[i]);
    } else {
      const std::string_view value = argv[++i];
      if (arg == "--json" && !value.empty()) {
        o.json_path = value;
        continue;
      }
      if (arg == "--frames" && parse_number(value, o.frames) && o.frames >= 1 && o.frames <= 256) continue;
      if (arg == "--seconds-per-case" && parse_number(value, o.seconds_per_case) && o.seconds_per_case > 0.0 &&
          o.seconds_per_case <= 30.0)
        continue;
      std::fprintf(stderr, "bench_detector: bad value '%s' for %s\n", argv[i], argv[i - 1]);
    }
    print_usage(stderr, argv[0]);
    exit_code = 2;
    return std::nullopt;
  }
  return o;
}

// Best effort: stay on the CPU we started on, so the caches and the clock stay ours.
int pin_to_current_cpu() {
  const int cpu = sched_getcpu();
  if (cpu < 0) return -1;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0 ? cpu : -1;
}

struct CaseResult {
  std::string name;
  double median_us = 0.0;
  double p99_us = 0.0;
  std::size_t samples = 0;
  std::string note;
};

enum class Input { cold, hot };

// Work on one pair; returns something derived from the output so it cannot be optimised away.
using PairWork = std::function<std::uint64_t(const bench::BenchPair&)>;

void evict_pair(const bench::BenchPair& pair) {
  for (const BayerImage& image : pair.image) bench::evict_from_caches(image.pixels.data(), image.pixels.size());
}

std::uint64_t g_sink = 0;  // keeps every case's result alive

// Cycles over the pairs until the budget is spent (at least one pass). Cold: the pair is
// flushed from the caches before each sample. Hot: the pair is processed once untimed first, so
// it sits in the caches.
CaseResult run_case(std::string name, const std::vector<bench::BenchPair>& pairs, double budget_s, Input input,
                    const PairWork& work, std::string note = {}) {
  for (const bench::BenchPair& pair : pairs) g_sink += work(pair);  // warm-up: code, buffers, branch predictors
  std::vector<std::int64_t> ns;
  ns.reserve(kMaxSamples);
  const auto started = Clock::now();
  const auto budget = std::chrono::duration<double>(budget_s);
  for (std::size_t k = 0; ns.size() < kMaxSamples; ++k) {
    if (ns.size() >= pairs.size() && Clock::now() - started >= budget) break;
    const bench::BenchPair& pair = pairs[k % pairs.size()];
    if (input == Input::cold)
      evict_pair(pair);
    else
      g_sink += work(pair);
    const auto t0 = Clock::now();
    g_sink += work(pair);
    const auto t1 = Clock::now();
    ns.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
  }
  std::sort(ns.begin(), ns.end());
  auto at = [&](double q) {
    return static_cast<double>(ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]) / 1000.0;
  };
  return {std::move(name), at(0.5), at(0.99), ns.size(), std::move(note)};
}

std::string candidate_text(const rt::Candidate& c) {
  char text[160];
  std::snprintf(text, sizeof text, "(x %.17g, y %.17g, score %d, pixels %d, clipped %d)", c.x, c.y, c.score,
                c.pixels, c.clipped ? 1 : 0);
  return text;
}

// The fast detector must return exactly the reference's candidates and stats; the timings of a
// detector that computes something else would mean nothing.
bool same_result(std::span<const rt::Candidate> want, const rt::DetectorStats& want_stats,
                 std::span<const rt::Candidate> got, const rt::DetectorStats& got_stats, const std::string& where) {
  if (std::equal(want.begin(), want.end(), got.begin(), got.end()) && want_stats == got_stats) return true;
  std::fprintf(stderr, "bench_detector: %s: fast detector differs from the reference\n", where.c_str());
  std::fprintf(stderr, "  reference: %zu candidates, stats dart %d filtered %d regions %d truncated %d\n", want.size(),
               want_stats.dart_pixels, want_stats.filtered_pixels, want_stats.regions, want_stats.truncated ? 1 : 0);
  std::fprintf(stderr, "  fast:      %zu candidates, stats dart %d filtered %d regions %d truncated %d\n", got.size(),
               got_stats.dart_pixels, got_stats.filtered_pixels, got_stats.regions, got_stats.truncated ? 1 : 0);
  for (std::size_t i = 0; i < std::max(want.size(), got.size()); ++i) {
    std::fprintf(stderr, "  #%zu reference %s\n", i, i < want.size() ? candidate_text(want[i]).c_str() : "-");
    std::fprintf(stderr, "  #%zu fast      %s\n", i, i < got.size() ? candidate_text(got[i]).c_str() : "-");
  }
  return false;
}

struct Goal {
  std::string name;
  double value = 0.0;
  std::string relation;  // "<=" or ">="
  double target = 0.0;
  bool available = true;
  bool pass() const { return available && (relation == "<=" ? value <= target : value >= target); }
};

const CaseResult* find_case(const std::vector<CaseResult>& cases, std::string_view name) {
  for (const CaseResult& c : cases)
    if (c.name == name) return &c;
  return nullptr;
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  int exit_code = 0;
  const std::optional<Options> parsed = parse_options(argc, argv, exit_code);
  if (!parsed) return exit_code;
  const Options& opt = *parsed;
  const auto started = Clock::now();

  const int cpu = pin_to_current_cpu();
  cv::setNumThreads(1);
  const int bayer_code = bench::bayer_rggb_to_bgr_code();
  if (bayer_code < 0) {
    std::fprintf(stderr, "bench_detector: no OpenCV Bayer code demosaics an RGGB mosaic correctly\n");
    return 1;
  }
  const char* bayer_code_name = bench::bayer_code_name(bayer_code);

  const std::vector<bench::BenchPair> pairs = bench::render_bench_pairs(opt.frames);
  const int width = pairs[0].image[0].width, height = pairs[0].image[0].height;
  const rt::DetectorConfig config;

  // One detector per camera, as the replay runs them.
  std::vector<rt::ReferenceDetector> reference;
  for (int c = 0; c < 2; ++c) reference.emplace_back(config, width, height);
  std::vector<rt::KernelLevel> levels;
  for (rt::KernelLevel level : rt::compiled_kernel_levels())
    if (rt::kernel_level_runs_here(level)) levels.push_back(level);
  const rt::KernelLevel best_level = rt::best_kernel_level();
  std::vector<std::vector<rt::FastDetector>> fast(levels.size());
  for (std::size_t l = 0; l < levels.size(); ++l)
    for (int c = 0; c < 2; ++c) fast[l].emplace_back(config, width, height, levels[l]);
  std::vector<rt::FastDetector> fast_best;
  for (int c = 0; c < 2; ++c) fast_best.emplace_back(config, width, height, best_level);

  // Every level must agree with the reference on every benchmark frame, full and ROI.
  int pairs_with_dart = 0, rois_with_dart = 0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    bool both = true;
    for (std::size_t c = 0; c < 2; ++c) {
      const BayerView view = pairs[p].image[c].view();
      for (int mode = 0; mode < 2; ++mode) {
        const auto want = mode == 0 ? reference[c].detect(view) : reference[c].detect(view, pairs[p].roi[c]);
        if (mode == 0) both = both && !want.empty();
        if (mode == 1) rois_with_dart += want.empty() ? 0 : 1;
        for (std::size_t l = 0; l < levels.size(); ++l) {
          rt::FastDetector& d = fast[l][c];
          const auto got = mode == 0 ? d.detect(view) : d.detect(view, pairs[p].roi[c]);
          const std::string where = "pair " + std::to_string(p) + " camera " + std::to_string(c) + " level " +
                                    std::string(rt::kernel_level_name(levels[l])) + (mode == 0 ? " full" : " roi128");
          if (!same_result(want, reference[c].stats(), got, d.stats(), where)) return 1;
        }
      }
    }
    pairs_with_dart += both ? 1 : 0;
  }

  std::printf("bench_detector: %d stereo pairs %dx%d BayerRG8 (simulator), dart found by the reference in both "
              "images of %d pairs, in %d of %d ROI windows\n",
              opt.frames, width, height, pairs_with_dart, rois_with_dart, 2 * opt.frames);
  std::printf("levels here:");
  for (rt::KernelLevel level : levels) std::printf(" %s", std::string(rt::kernel_level_name(level)).c_str());
  std::printf(" (best %s); all agree with the reference on every frame (full and ROI)\n",
              std::string(rt::kernel_level_name(best_level)).c_str());
  std::printf("cpu %s; floor reads with %s; OpenCV %s, %d thread, %s; budget %.2f s per case\n",
              cpu >= 0 ? ("pinned to " + std::to_string(cpu)).c_str() : "not pinned",
              std::string(bench::sum_bytes_isa()).c_str(), CV_VERSION, cv::getNumThreads(), bayer_code_name,
              opt.seconds_per_case);

  // One pipeline per camera like the detectors (cv::Mat copies would share their buffers).
  std::vector<bench::OpenCvPipeline> opencv_per_camera;
  for (int c = 0; c < 2; ++c) opencv_per_camera.emplace_back(config, width, height, bayer_code);

  // Sanity: OpenCV's best box against the fast detector's best candidate.
  int opencv_agrees = 0, opencv_compared = 0;
  double first_distance = -1.0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    for (std::size_t c = 0; c < 2; ++c) {
      const auto found = fast_best[c].detect(pairs[p].image[c].view());
      if (found.empty()) continue;
      const bench::OpenCvResult r = opencv_per_camera[c].run(pairs[p].image[c].view());
      const double d = std::hypot(r.x - found[0].x, r.y - found[0].y);
      if (first_distance < 0.0) {
        first_distance = d;
        std::printf("sanity, pair %zu camera %zu: fast (%s) dart at (%.2f, %.2f), OpenCV best 5x5 box at (%.2f, %.2f) "
                    "holding %.0f px: %.2f px apart\n",
                    p, c, std::string(rt::kernel_level_name(best_level)).c_str(), found[0].x, found[0].y, r.x, r.y,
                    r.best_box, d);
      }
      ++opencv_compared;
      opencv_agrees += d <= 3.0 ? 1 : 0;
    }
  }
  std::printf("sanity: OpenCV within 3 px of the fast detector's best candidate in %d of %d images with a dart\n",
              opencv_agrees, opencv_compared);

  const double budget = opt.seconds_per_case;
  std::vector<CaseResult> cases;
  auto floor_read = [](const bench::BenchPair& pair) {
    std::uint64_t sum = 0;
    for (const BayerImage& image : pair.image) sum += bench::sum_bytes(image.pixels.data(), image.pixels.size());
    return sum;
  };
  cases.push_back(run_case("floor_cold_read_pair", pairs, budget, Input::cold, floor_read));
  cases.push_back(run_case("floor_hot_read_pair", pairs, budget, Input::hot, floor_read));

  // The same for the bytes of the two ROI windows only: 128 rows of 128 bytes, one sensor row
  // apart, which the prefetchers stream less well than a whole frame.
  auto floor_read_roi = [](const bench::BenchPair& pair) {
    std::uint64_t sum = 0;
    for (std::size_t c = 0; c < 2; ++c) {
      const BayerView window = crop(pair.image[c].view(), pair.roi[c]);
      for (int y = 0; y < window.height; ++y) sum += bench::sum_bytes(window.row(y), static_cast<std::size_t>(window.width));
    }
    return sum;
  };
  cases.push_back(run_case("floor_cold_read_roi128_pair", pairs, budget, Input::cold, floor_read_roi));

  cases.push_back(run_case("reference_pair", pairs, budget, Input::cold, [&](const bench::BenchPair& pair) {
    std::uint64_t n = 0;
    for (std::size_t c = 0; c < 2; ++c) n += reference[c].detect(pair.image[c].view()).size();
    return n;
  }));

  auto full_pair = [](std::vector<rt::FastDetector>& d) {
    return [&d](const bench::BenchPair& pair) {
      std::uint64_t n = 0;
      for (std::size_t c = 0; c < 2; ++c) n += d[c].detect(pair.image[c].view()).size();
      return n;
    };
  };
  auto roi_pair = [](std::vector<rt::FastDetector>& d) {
    return [&d](const bench::BenchPair& pair) {
      std::uint64_t n = 0;
      for (std::size_t c = 0; c < 2; ++c) n += d[c].detect(pair.image[c].view(), pair.roi[c]).size();
      return n;
    };
  };
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const std::string name(rt::kernel_level_name(levels[l]));
    cases.push_back(run_case(name + "_pair", pairs, budget, Input::cold, full_pair(fast[l])));
    cases.push_back(run_case(name + "_roi128_pair", pairs, budget, Input::cold, roi_pair(fast[l])));
  }
  const std::string best_note = "= " + std::string(rt::kernel_level_name(best_level)) + ", measured again";
  cases.push_back(run_case("best_pair", pairs, budget, Input::cold, full_pair(fast_best), best_note));
  cases.push_back(run_case("best_roi128_pair", pairs, budget, Input::cold, roi_pair(fast_best), best_note));
  cases.push_back(run_case("best_pair_hot", pairs, budget, Input::hot, full_pair(fast_best), best_note));
  cases.push_back(run_case("best_roi128_pair_hot", pairs, budget, Input::hot, roi_pair(fast_best), best_note));

  cases.push_back(run_case("opencv_pair", pairs, budget, Input::cold, [&](const bench::BenchPair& pair) {
    double s = 0.0;
    for (std::size_t c = 0; c < 2; ++c) s += opencv_per_camera[c].run(pair.image[c].view()).x;
    return static_cast<std::uint64_t>(s);
  }));

  auto median = [&](std::string_view name) {
    const CaseResult* c = find_case(cases, name);
    return c ? c->median_us : std::nan("");
  };
  const bool have_avx2 = find_case(cases, "avx2_pair") != nullptr;
  const double opencv_over_best = median("opencv_pair") / median("best_pair");
  const double opencv_over_avx2 = have_avx2 ? median("opencv_pair") / median("avx2_pair") : std::nan("");
  const double best_over_floor = median("best_pair") / median("floor_cold_read_pair");
  const double best_roi_over_floor = median("best_roi128_pair") / median("floor_cold_read_roi128_pair");
  const std::vector<Goal> goals = {
      {"best_pair_median_us", median("best_pair"), "<=", 100.0},
      {"opencv_over_best", opencv_over_best, ">=", 30.0},
      {"opencv_over_avx2", opencv_over_avx2, ">=", 15.0, have_avx2},
      {"best_over_floor_cold", best_over_floor, "<=", 6.0},
      {"best_roi128_pair_median_us", median("best_roi128_pair"), "<=", 10.0},
  };

  std::printf("\n%-28s %12s %12s %9s\n", "per stereo pair (us)", "median", "p99", "samples");
  for (const CaseResult& c : cases)
    std::printf("%-28s %12.2f %12.2f %9zu  %s\n", c.name.c_str(), c.median_us, c.p99_us, c.samples, c.note.c_str());
  std::printf("\ncold = pair flushed from the caches (clflush + mfence) before each sample; hot = processed once "
              "untimed first\n");
  std::printf("opencv/best          %8.1f x   (goal >= 30x)\n", opencv_over_best);
  std::printf("opencv/avx2          %8.1f x   (goal >= 15x)\n", opencv_over_avx2);
  std::printf("best/floor_cold      %8.2f x   (goal <= 6x)\n", best_over_floor);
  std::printf("best_roi128/floor_cold_roi128 %6.2f x   (no goal; how much of the ROI time is memory)\n",
              best_roi_over_floor);
  std::printf("\n%-28s %10s %10s  %s\n", "goal (issue 4, medians)", "value", "target", "result");
  for (const Goal& g : goals)
    std::printf("%-28s %10.2f %3s%7.1f  %s\n", g.name.c_str(), g.value, g.relation.c_str(), g.target,
                !g.available ? "n/a" : g.pass() ? "PASS" : "MISS");
  const double total_s = std::chrono::duration<double>(Clock::now() - started).count();
  std::printf("total %.1f s (sink %llu)\n", total_s, static_cast<unsigned long long>(g_sink & 0xff));

  if (!opt.json_path.empty()) {
    std::ofstream out(opt.json_path);
    auto number = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("null"); };
    out << "{\"cases\": {";
    for (std::size_t i = 0; i < cases.size(); ++i)
      out << (i ? ", " : "") << json_string(cases[i].name) << ": {\"median_us\": " << number(cases[i].median_us)
          << ", \"p99_us\": " << number(cases[i].p99_us) << ", \"samples\": " << cases[i].samples << "}";
    out << "},\n \"ratios\": {\"opencv_over_best\": " << number(opencv_over_best)
        << ", \"opencv_over_avx2\": " << number(opencv_over_avx2)
        << ", \"best_over_floor_cold\": " << number(best_over_floor)
        << ", \"best_roi128_over_floor_cold_roi128\": " << number(best_roi_over_floor) << "},\n \"goals\": {";
    for (std::size_t i = 0; i < goals.size(); ++i)
      out << (i ? ", " : "") << json_string(goals[i].name) << ": {\"value\": " << number(goals[i].value)
          << ", \"relation\": " << json_string(goals[i].relation) << ", \"target\": " << number(goals[i].target)
          << ", \"result\": " << json_string(!goals[i].available ? "n/a" : goals[i].pass() ? "PASS" : "MISS") << "}";
    out << "},\n \"best_level\": " << json_string(rt::kernel_level_name(best_level))
        << ", \"best_cases\": \"measured separately with a detector built for the best level\""
        << ", \"levels\": [";
    for (std::size_t l = 0; l < levels.size(); ++l) out << (l ? ", " : "") << json_string(rt::kernel_level_name(levels[l]));
    out << "], \"frames\": " << opt.frames << ", \"pairs_with_dart\": " << pairs_with_dart
        << ", \"seconds_per_case\": " << number(opt.seconds_per_case) << ", \"cpu\": " << cpu
        << ", \"floor_isa\": " << json_string(bench::sum_bytes_isa()) << ", \"opencv_version\": " << json_string(CV_VERSION)
        << ", \"opencv_bayer_code\": " << json_string(bayer_code_name)
        << ", \"opencv_within_3px\": " << opencv_agrees << ", \"opencv_compared\": " << opencv_compared
        << ", \"total_s\": " << number(total_s) << "}\n";
    if (!out) {
      std::fprintf(stderr, "bench_detector: cannot write %s\n", opt.json_path.c_str());
      return 1;
    }
  }
  return 0;
}
