#include "run_config_keys.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "dartcatch/drivers/trigger/trigger_log.hpp"
#include "trigger_sources.hpp"

namespace dartcatch::tools::run_config_detail {

namespace {

using Message = std::optional<std::string>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxCpu = 1023;       // CPU_SETSIZE - 1: what an affinity mask can name
constexpr int kMaxWorkers = 16;
constexpr long long kMaxPriority = 99;

// Shortest text that reads back to the same double, so a written file loads to equal values;
// plain decimals ("100", "0.0159") where they are readable, exponents only for extremes.
std::string shortest(double value) {
  char buffer[64];
  const double magnitude = std::fabs(value);
  const bool plain = value == 0.0 || (magnitude >= 1e-4 && magnitude < 1e15);
  const auto [end, ec] = plain ? std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed)
                               : std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec != std::errc{}) return "nan";
  return std::string(buffer, end);
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  out += '"';
  return out;
}

std::string got(const YamlNode& node) {
  if (node.kind != YamlNode::Kind::scalar) return yaml_kind_name(node.kind);
  return "'" + node.scalar + "'";
}

std::string type_error(const std::string& key, std::string_view expected, const YamlNode& node) {
  return key + ": expected " + std::string(expected) + ", got " + got(node);
}

// Numbers are plain scalars; a quoted "5" is text, as in YAML.
std::optional<double> as_number(const YamlNode& node) {
  if (node.kind != YamlNode::Kind::scalar || node.quoted || node.scalar.empty()) return std::nullopt;
  const std::string& text = node.scalar;
  const char* begin = text.data() + (text.front() == '+' ? 1 : 0);
  const char* end = text.data() + text.size();
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc{} || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

template <class Wide>
std::optional<Wide> as_integer(const YamlNode& node, bool* out_of_range) {
  *out_of_range = false;
  if (node.kind != YamlNode::Kind::scalar || node.quoted || node.scalar.empty()) return std::nullopt;
  const std::string& text = node.scalar;
  const char* begin = text.data() + (text.front() == '+' ? 1 : 0);
  const char* end = text.data() + text.size();
  Wide value{};
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::result_out_of_range && ptr == end) *out_of_range = true;
  if (ec != std::errc{} || ptr != end) return std::nullopt;
  return value;
}

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;  // lo itself excluded ("> 0")

  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && v <= hi; }
  std::string describe() const {
    if (hi == kInf) return (lo_open ? "> " : ">= ") + shortest(lo);
    if (lo_open) return "> " + shortest(lo) + " and <= " + shortest(hi);
    return shortest(lo) + ".." + shortest(hi);
  }
};

Range closed(double lo, double hi) { return Range{lo, hi, false}; }
Range positive(double hi = kInf) { return Range{0.0, hi, true}; }

std::string range_error(const std::string& key, const Range& range, const std::string& value) {
  return key + ": must be " + range.describe() + ", got " + value;
}

// The table under construction; key_specs() builds it once and keeps it.
std::vector<KeySpec> g_building;

void add(KeySpec spec) { g_building.push_back(std::move(spec)); }

// A real number stored as `scale` times the value in the file (m/s² for g, ...).
template <class Get>
void real(const std::string& name, Get get, Range range, double scale = 1.0) {
  KeySpec spec;
  spec.name = name;
  spec.check = [name, get, range, scale](const RunConfig& c) -> Message {
    const double v = get(c) / scale;
    if (range.contains(v)) return std::nullopt;
    return range_error(name, range, shortest(v));
  };
  spec.read = [name, get, scale, check = spec.check](const YamlNode& node, RunConfig& c) -> Message {
    const auto v = as_number(node);
    if (!v) return type_error(name, "a number", node);
    get(c) = *v * scale;
    return check(c);
  };
  spec.write = [get, scale](const RunConfig& c) -> Message {
    const double stored = get(c);
    if (scale == 1.0) return shortest(stored);
    // The file value v must give back `stored` as v * scale; the quotient can be an ulp off.
    double v = stored / scale;
    for (int step = 0; step < 4 && v * scale != stored; ++step) {
      v = std::nextafter(v, v * scale < stored ? kInf : -kInf);
    }
    return shortest(v);
  };
  add(std::move(spec));
}

// Nanoseconds written in the file as milliseconds (a fraction allowed).
template <class Get>
void milliseconds(const std::string& name, Get get, Range range_ms) {
  KeySpec spec;
  spec.name = name;
  spec.check = [name, get, range_ms](const RunConfig& c) -> Message {
    const double ms = static_cast<double>(get(c)) / 1e6;
    if (range_ms.contains(ms)) return std::nullopt;
    return range_error(name, range_ms, shortest(ms));
  };
  spec.read = [name, get, range_ms, check = spec.check](const YamlNode& node, RunConfig& c) -> Message {
    const auto ms = as_number(node);
    if (!ms) return type_error(name, "a number of milliseconds", node);
    if (!range_ms.contains(*ms)) return range_error(name, range_ms, shortest(*ms));
    get(c) = static_cast<std::int64_t>(std::llround(*ms * 1e6));
    return check(c);
  };
  spec.write = [get](const RunConfig& c) -> Message { return shortest(static_cast<double>(get(c)) / 1e6); };
  add(std::move(spec));
}

// An integer field of any width; the range is checked before narrowing.
template <class Get>
void integer(const std::string& name, Get get, long long lo, long long hi) {
  const std::string describe = std::to_string(lo) + ".." + std::to_string(hi);
  KeySpec spec;
  spec.name = name;
  spec.check = [name, get, lo, hi, describe](const RunConfig& c) -> Message {
    const auto v = static_cast<long long>(get(c));
    if (v >= lo && v <= hi) return std::nullopt;
    return name + ": must be " + describe + ", got " + std::to_string(v);
  };
  spec.read = [name, get, lo, hi, describe](const YamlNode& node, RunConfig& c) -> Message {
    bool huge = false;
    const auto v = as_integer<long long>(node, &huge);
    if (huge) return name + ": must be " + describe + ", got " + node.scalar;
    if (!v) return type_error(name, "an integer", node);
    if (*v < lo || *v > hi) return name + ": must be " + describe + ", got " + std::to_string(*v);
    using Field = std::remove_reference_t<decltype(get(c))>;
    get(c) = static_cast<Field>(*v);
    return std::nullopt;
  };
  spec.write = [get](const RunConfig& c) -> Message { return std::to_string(get(c)); };
  add(std::move(spec));
}

template <class Get>
void flag(const std::string& name, Get get) {
  KeySpec spec;
  spec.name = name;
  spec.check = [](const RunConfig&) -> Message { return std::nullopt; };
  spec.read = [name, get](const YamlNode& node, RunConfig& c) -> Message {
    if (node.kind == YamlNode::Kind::scalar && !node.quoted && (node.scalar == "true" || node.scalar == "false")) {
      get(c) = node.scalar == "true";
      return std::nullopt;
    }
    return type_error(name, "true or false", node);
  };
  spec.write = [get](const RunConfig& c) -> Message { return std::string(get(c) ? "true" : "false"); };
  add(std::move(spec));
}

template <class Get, class Check>
void text(const std::string& name, Get get, Check check_text) {
  KeySpec spec;
  spec.name = name;
  spec.check = [get, check_text](const RunConfig& c) -> Message { return check_text(get(c)); };
  spec.read = [name, get, check = spec.check](const YamlNode& node, RunConfig& c) -> Message {
    if (node.kind != YamlNode::Kind::scalar) return type_error(name, "a string", node);
    get(c) = node.scalar;
    return check(c);
  };
  spec.write = [get](const RunConfig& c) -> Message { return quoted(get(c)); };
  add(std::move(spec));
}

Message cpus_problem(const std::string& name, const std::vector<int>& cpus) {
  for (const int cpu : cpus) {
    if (cpu < 0 || cpu > kMaxCpu) {
      return name + ": CPU " + std::to_string(cpu) + " must be 0.." + std::to_string(kMaxCpu);
    }
  }
  return std::nullopt;
}

std::string format_cpus(const std::vector<int>& cpus) {
  std::string out = "[";
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(cpus[i]);
  }
  return out + "]";
}

Message read_cpus(const std::string& name, const YamlNode& node, std::vector<int>& cpus) {
  if (node.kind != YamlNode::Kind::sequence) return type_error(name, "a list of CPU numbers like [0, 1]", node);
  std::vector<int> parsed;
  for (const YamlNode& item : node.children) {
    bool huge = false;
    const auto v = as_integer<long long>(item, &huge);
    if (!v && !huge) return type_error(name, "a list of CPU numbers like [0, 1]", item);
    if (huge || *v < 0 || *v > kMaxCpu) {
      return name + ": CPU " + item.scalar + " must be 0.." + std::to_string(kMaxCpu);
    }
    parsed.push_back(static_cast<int>(*v));
  }
  cpus = std::move(parsed);
  return std::nullopt;
}

template <class Get>
void cpu_list(const std::string& name, Get get) {
  KeySpec spec;
  spec.name = name;
  spec.check = [name, get](const RunConfig& c) -> Message { return cpus_problem(name, get(c)); };
  spec.read = [name, get](const YamlNode& node, RunConfig& c) -> Message { return read_cpus(name, node, get(c)); };
  spec.write = [get](const RunConfig& c) -> Message { return format_cpus(get(c)); };
  add(std::move(spec));
}

// A thread's scheduling: `<prefix>.priority` and `<prefix>.cpus`.
template <class Get>
void thread(const std::string& prefix, Get get) {
  integer(prefix + ".priority", [get](auto& c) -> auto& { return get(c).priority; }, 0, kMaxPriority);
  cpu_list(prefix + ".cpus", [get](auto& c) -> auto& { return get(c).cpus; });
}

// Per-worker CPU lists are keys of their own (`detector.worker1_cpus: [3]`): the subset has no
// nested sequences. An empty list (or a missing key) means "use detector.cpus".
void worker_cpus(int worker) {
  const std::string name = "detector.worker" + std::to_string(worker) + "_cpus";
  const auto index = static_cast<std::size_t>(worker);
  KeySpec spec;
  spec.name = name;
  spec.check = [name, index](const RunConfig& c) -> Message {
    const auto& lists = c.pipeline.worker_cpus;
    return index < lists.size() ? cpus_problem(name, lists[index]) : std::nullopt;
  };
  spec.read = [name, index](const YamlNode& node, RunConfig& c) -> Message {
    auto& lists = c.pipeline.worker_cpus;
    if (lists.size() <= index) lists.resize(index + 1);
    return read_cpus(name, node, lists[index]);
  };
  spec.write = [index](const RunConfig& c) -> Message {
    const auto& lists = c.pipeline.worker_cpus;
    if (index >= lists.size()) return std::nullopt;
    return format_cpus(lists[index]);
  };
  add(std::move(spec));
}

template <class Get>
void vector3(const std::string& name, Get get, Range range) {
  KeySpec spec;
  spec.name = name;
  spec.check = [name, get, range](const RunConfig& c) -> Message {
    for (int i = 0; i < 3; ++i) {
      if (!range.contains(get(c)[i])) return range_error(name, range, shortest(get(c)[i]));
    }
    return std::nullopt;
  };
  spec.read = [name, get, check = spec.check](const YamlNode& node, RunConfig& c) -> Message {
    if (node.kind != YamlNode::Kind::sequence || node.children.size() != 3) {
      return type_error(name, "three numbers [x, y, z]", node);
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      const auto n = as_number(node.children[static_cast<std::size_t>(i)]);
      if (!n) return type_error(name, "three numbers [x, y, z]", node.children[static_cast<std::size_t>(i)]);
      v[i] = *n;
    }
    get(c) = v;
    return check(c);
  };
  spec.write = [get](const RunConfig& c) -> Message {
    return "[" + shortest(get(c)[0]) + ", " + shortest(get(c)[1]) + ", " + shortest(get(c)[2]) + "]";
  };
  add(std::move(spec));
}

void detector_implementation() {
  const std::string name = "detector.implementation";
  KeySpec spec;
  spec.name = name;
  spec.check = [](const RunConfig&) -> Message { return std::nullopt; };
  spec.read = [name](const YamlNode& node, RunConfig& c) -> Message {
    const auto parsed =
        node.kind == YamlNode::Kind::scalar ? rt::parse_detector_implementation(node.scalar) : std::nullopt;
    if (!parsed) return type_error(name, "one of " + std::string(rt::detector_implementation_choices()), node);
    c.pipeline.detector_implementation = *parsed;
    return std::nullopt;
  };
  spec.write = [](const RunConfig& c) -> Message {
    return std::string(rt::detector_implementation_name(c.pipeline.detector_implementation));
  };
  add(std::move(spec));
}

void measurement_model() {
  const std::string name = "tracker.model";
  KeySpec spec;
  spec.name = name;
  spec.check = [](const RunConfig&) -> Message { return std::nullopt; };
  spec.read = [name](const YamlNode& node, RunConfig& c) -> Message {
    const auto parsed = node.kind == YamlNode::Kind::scalar ? rt::parse_measurement_model(node.scalar) : std::nullopt;
    if (!parsed) return type_error(name, "one of " + std::string(rt::kMeasurementModelChoices), node);
    c.pipeline.stereo.model = *parsed;
    return std::nullopt;
  };
  spec.write = [](const RunConfig& c) -> Message {
    return std::string(rt::measurement_model_name(c.pipeline.stereo.model));
  };
  add(std::move(spec));
}

void candidate_position() {
  const std::string name = "detector.position";
  KeySpec spec;
  spec.name = name;
  spec.check = [name](const RunConfig& c) -> Message {
    const auto p = c.pipeline.detector.position;
    if (p == rt::CandidatePosition::tie_centroid || p == rt::CandidatePosition::blob_centroid) return std::nullopt;
    return name + ": must be tie_centroid or blob_centroid";
  };
  spec.read = [name](const YamlNode& node, RunConfig& c) -> Message {
    if (node.kind == YamlNode::Kind::scalar && node.scalar == "tie_centroid") {
      c.pipeline.detector.position = rt::CandidatePosition::tie_centroid;
    } else if (node.kind == YamlNode::Kind::scalar && node.scalar == "blob_centroid") {
      c.pipeline.detector.position = rt::CandidatePosition::blob_centroid;
    } else {
      return type_error(name, "tie_centroid or blob_centroid", node);
    }
    return std::nullopt;
  };
  spec.write = [](const RunConfig& c) -> Message {
    return std::string(c.pipeline.detector.position == rt::CandidatePosition::tie_centroid ? "tie_centroid"
                                                                                            : "blob_centroid");
  };
  add(std::move(spec));
}

// An ROI side: even (Bayer phase and camera offset granularity) and within a sensor.
template <class Get>
void roi_side(const std::string& name, Get get) {
  integer(name, get, 16, 4096);
  KeySpec& spec = g_building.back();
  spec.check = [name, get, range = std::move(spec.check)](const RunConfig& c) -> Message {
    if (auto problem = range(c)) return problem;
    if (get(c) % 2 != 0) return name + ": must be even and 16..4096, got " + std::to_string(get(c));
    return std::nullopt;
  };
  spec.read = [read = std::move(spec.read), check = spec.check](const YamlNode& node, RunConfig& c) -> Message {
    if (auto problem = read(node, c)) return problem;
    return check(c);
  };
}

Message cameras_problem(const std::string& value) {
  if (value == "sim" || value == "aravis" || value == "aravis-fake") return std::nullopt;
  return "cameras: must be \"sim\" (the simulated cameras), \"aravis\" (GigE/USB3 Vision cameras named by "
         "aravis.camera0/camera1) or \"aravis-fake\" (two simulated GigE cameras serving the simulated scene); got '" +
         value + "'";
}

Message aravis_id_problem(const std::string& name, const std::string& value) {
  if (!value.empty()) return std::nullopt;
  return name + ": must name the camera (device id, serial number or IP address; `dartcatch cameras` lists them)";
}

Message one_of(const std::string& name, const std::string& value, std::initializer_list<const char*> choices) {
  std::string list;
  for (const char* c : choices) {
    if (value == c) return std::nullopt;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  return name + ": must be one of " + list + "; got '" + value + "'";
}

Message feature_name_problem(const std::string& name, const std::string& value, bool may_be_empty) {
  if (value.empty() && may_be_empty) return std::nullopt;
  const bool ok = !value.empty() && value.size() <= 64 &&
                  std::all_of(value.begin(), value.end(), [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)); });
  if (ok) return std::nullopt;
  return name + ": must be a GenICam enumeration entry (letters and digits" + (may_be_empty ? ", or \"\" to leave it" : "") +
         "); got '" + value + "'";
}

Message setpoints_problem(const std::string& value) {
  if (value == "sim-robot" || value == "can") return std::nullopt;
  return "setpoints: must be \"sim-robot\" (the in-process simulated robot) or \"can\" (the CAN bus, section can:); got '" +
         value + "'";
}

Message can_interface_problem(const std::string& value) {
  // IFNAMSIZ - 1 characters, no '/' or blanks (what the kernel accepts as an interface name).
  const bool ok = !value.empty() && value.size() <= 15 && value.find_first_of("/ \t") == std::string::npos;
  if (ok) return std::nullopt;
  return "can.interface: must be an interface name of 1..15 characters without '/' or blanks, got '" + value + "'";
}

std::string hex_id(std::uint32_t id) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%03X", static_cast<unsigned>(id));
  return text;
}

// An 11-bit CAN identifier, written in hex ("0x120"); the file may give it in hex or decimal.
template <class Get>
void can_id(const std::string& name, Get get) {
  KeySpec spec;
  spec.name = name;
  spec.check = [name, get](const RunConfig& c) -> Message {
    if (get(c) <= can::kMaxStandardId) return std::nullopt;
    return name + ": must be an 11-bit identifier 0x000..0x7FF, got " + hex_id(get(c));
  };
  spec.read = [name, get](const YamlNode& node, RunConfig& c) -> Message {
    const std::string& text = node.scalar;
    if (node.kind != YamlNode::Kind::scalar || node.quoted || text.empty()) {
      return type_error(name, "a CAN identifier like 0x120", node);
    }
    const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
    unsigned long long value = 0;
    const char* begin = text.data() + (hex ? 2 : 0);
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(begin, end, value, hex ? 16 : 10);
    if (ec != std::errc{} || ptr != end) return type_error(name, "a CAN identifier like 0x120", node);
    if (value > can::kMaxStandardId) return name + ": must be an 11-bit identifier 0x000..0x7FF, got " + text;
    get(c) = static_cast<std::uint32_t>(value);
    return std::nullopt;
  };
  spec.write = [get](const RunConfig& c) -> Message { return hex_id(get(c)); };
  add(std::move(spec));
}

Message shm_prefix_problem(const std::string& value) {
  // POSIX shared-memory names: one leading '/', no other; room for "-cam<N>" within NAME_MAX.
  const bool ok = value.size() >= 2 && value.size() <= 200 && value.front() == '/' &&
                  value.find('/', 1) == std::string::npos;
  if (ok) return std::nullopt;
  return "shm.prefix: must be '/' followed by 1..199 characters without '/', got '" + value + "'";
}

// The field a key sets, for the const and the mutable configuration alike.
#define FIELD(path) [](auto& c) -> auto& { return c.path; }

void build_specs() {
  text("cameras", FIELD(cameras), cameras_problem);
  text("setpoints", FIELD(setpoints), setpoints_problem);
  real("duration_s", FIELD(duration_s), closed(0.0, 1e7));
  real("status_interval_s", FIELD(status_interval_s), positive(3600.0));

  integer("sim.seed", FIELD(sim.scene.seed), 0, std::numeric_limits<long long>::max());
  real("sim.fps", FIELD(sim.scene.fps), closed(1.0, 2000.0));
  integer("sim.throws", FIELD(sim.scene.throws), 0, 10000);
  real("sim.gap_between_throws_s", FIELD(sim.scene.gap_between_throws_s), closed(0.0, 60.0));
  real("sim.wobble_max_deg", FIELD(sim.scene.wobble_max_deg), closed(0.0, 45.0));
  real("sim.speed_min", FIELD(sim.scene.speed_min), positive(30.0));
  real("sim.speed_max", FIELD(sim.scene.speed_max), positive(30.0));
  real("sim.noise_sigma", FIELD(sim.scene.noise_sigma), closed(0.0, 50.0));
  integer("sim.distractors", FIELD(sim.scene.distractors), 0, 20);
  real("sim.drop_probability", FIELD(sim.scene.drop_probability), closed(0.0, 1.0));
  real("sim.incomplete_probability", FIELD(sim.scene.incomplete_probability), closed(0.0, 1.0));
  real("sim.late_probability", FIELD(sim.late_probability), closed(0.0, 1.0));
  integer("sim.late_ns", FIELD(sim.late_ns), 0, 1'000'000'000);
  real("sim.trigger_jitter_ns", FIELD(sim.scene.trigger_jitter_ns), closed(0.0, 1e6));
  integer("sim.exposure_ns", FIELD(sim.scene.exposure_ns), 1, 100'000'000);
  real("sim.link_bits_per_s", FIELD(sim.link_bits_per_s), positive(1e12));
  text("sim.trigger_log", FIELD(sim.trigger_log), [](const std::string& v) -> Message {
    if (v.empty()) return {};
    if (auto log = trigger::read_trigger_log(v); !log) return "sim.trigger_log: " + log.error().message;
    return {};
  });
  thread("sim.sensor_thread", FIELD(sim.sensor_thread));

  text("aravis.camera0", FIELD(aravis.camera0), [](const std::string& v) { return aravis_id_problem("aravis.camera0", v); });
  text("aravis.camera1", FIELD(aravis.camera1), [](const std::string& v) { return aravis_id_problem("aravis.camera1", v); });
  text("aravis.pixel_format", FIELD(aravis.pixel_format), [](const std::string& v) {
    return one_of("aravis.pixel_format", v, {"BayerRG8", "BayerGR8", "BayerGB8", "BayerBG8"});
  });
  real("aravis.exposure_us", FIELD(aravis.exposure_us), positive(1e7));
  real("aravis.gain", FIELD(aravis.gain), closed(0.0, 1e6));
  integer("aravis.packet_size", FIELD(aravis.packet_size), 0, 65535);
  real("aravis.frame_rate", FIELD(aravis.frame_rate), closed(0.0, 1e5));
  text("aravis.trigger_source", FIELD(aravis.trigger_source),
       [](const std::string& v) { return feature_name_problem("aravis.trigger_source", v, false); });
  text("aravis.trigger_activation", FIELD(aravis.trigger_activation),
       [](const std::string& v) { return feature_name_problem("aravis.trigger_activation", v, true); });
  text("aravis.clock", FIELD(aravis.clock), [](const std::string& v) { return one_of("aravis.clock", v, {"own", "host_realtime"}); });
  integer("aravis.socket_buffer_bytes", FIELD(aravis.socket_buffer_bytes), 0, 1 << 30);
  milliseconds("aravis.frame_retention_ms", FIELD(aravis.frame_retention_ns), closed(1.0, 10000.0));
  milliseconds("aravis.reconnect_interval_ms", FIELD(aravis.reconnect_interval_ns), closed(10.0, 60000.0));
  thread("aravis.stream_thread", FIELD(aravis.stream_thread));

  real("robot.max_accel_g", FIELD(robot.max_accel_mps2), positive(100.0), sim::kGravity);
  real("robot.max_speed_mps", FIELD(robot.max_speed_mps), positive(50.0));
  real("robot.reach_m", FIELD(robot.reach_m), positive(2.0));
  real("robot.bull_radius_m", FIELD(robot.bull_radius_m), positive(0.5));
  milliseconds("robot.return_after_ms", FIELD(robot.return_after_ns), closed(0.0, 10000.0));
  thread("robot.thread", FIELD(robot_thread));

  text("can.interface", FIELD(can.interface), can_interface_problem);
  flag("can.fd", FIELD(can.fd));
  can_id("can.setpoint_id", FIELD(can.ids.setpoint));
  can_id("can.heartbeat_id", FIELD(can.ids.heartbeat));
  can_id("can.robot_status_id", FIELD(can.ids.robot_status));
  can_id("can.sim_clock_id", FIELD(can.ids.sim_clock));
  real("can.heartbeat_hz", FIELD(can.heartbeat_hz), closed(0.1, 1000.0));
  real("can.robot_status_hz", FIELD(can.robot_status_hz), closed(0.1, 1000.0));
  milliseconds("can.robot_timeout_ms", FIELD(can.robot_timeout_ns), closed(1.0, 60000.0));
  milliseconds("can.reopen_ms", FIELD(can.reopen_ns), closed(1.0, 60000.0));
  milliseconds("can.resend_ms", FIELD(can.resend_ns), closed(0.05, 1000.0));
  integer("can.send_buffer_bytes", FIELD(can.send_buffer_bytes), 0, 16 * 1024 * 1024);
  thread("can.thread", FIELD(can_thread));
  thread("trigger.thread", FIELD(trigger_thread));
  text("trigger.source", FIELD(trigger.source), [](const std::string& v) { return one_of("trigger.source", v, {"sim", "gpio", "usb"}); });
  real("trigger.pulse_width_us", FIELD(trigger.pulse_width_us), closed(0.1, 100000.0));
  text("trigger.gpio.chip", FIELD(trigger.gpio_chip), [](const std::string&) -> Message { return std::nullopt; });
  text("trigger.gpio.output_line", FIELD(trigger.gpio_output_line), [](const std::string&) -> Message { return std::nullopt; });
  text("trigger.gpio.input_line", FIELD(trigger.gpio_input_line), [](const std::string&) -> Message { return std::nullopt; });
  integer("trigger.gpio.priority", FIELD(trigger.gpio_priority), 0, 99);
  text("trigger.usb.vid_pid", FIELD(trigger.usb_vid_pid), [](const std::string& v) -> Message {
    if (parse_vid_pid(v)) return std::nullopt;
    return "trigger.usb.vid_pid: must be VID:PID in hex (1209:0001), got '" + v + "'";
  });
  text("trigger.usb.serial", FIELD(trigger.usb_serial), [](const std::string&) -> Message { return std::nullopt; });
  real("trigger.usb.ping_rate_hz", FIELD(trigger.usb_ping_rate_hz), closed(0.1, 1000.0));

  detector_implementation();
  integer("detector.workers", FIELD(pipeline.detector_workers), 1, kMaxWorkers);
  thread("detector", FIELD(pipeline.detector_thread));
  milliseconds("detector.wake_ahead_ms", FIELD(pipeline.wake_ahead_ns), closed(0.0, 10.0));
  for (int worker = 0; worker < kMaxWorkers; ++worker) worker_cpus(worker);
  integer("detector.hue_min_deg", FIELD(pipeline.detector.hue_min_deg), 0, 360);
  integer("detector.hue_max_deg", FIELD(pipeline.detector.hue_max_deg), 0, 360);
  integer("detector.value_min", FIELD(pipeline.detector.value_min), 0, 510);
  integer("detector.value_max", FIELD(pipeline.detector.value_max), 0, 510);
  integer("detector.chroma_min", FIELD(pipeline.detector.chroma_min), 0, 510);
  integer("detector.min_neighbours", FIELD(pipeline.detector.min_neighbours), 1, 9);
  integer("detector.min_pixels", FIELD(pipeline.detector.min_pixels), 1, 10000);
  integer("detector.leaf_size", FIELD(pipeline.detector.leaf_size), 4, 1024);
  integer("detector.max_candidates", FIELD(pipeline.detector.max_candidates), 1, 16);
  candidate_position();
  real("detector.base_sigma_px", FIELD(pipeline.detector.base_sigma_px), closed(0.0, 10.0));

  thread("tracker", FIELD(pipeline.tracker));
  measurement_model();
  real("tracker.max_gap_m", FIELD(pipeline.stereo.max_gap_m), positive(1.0));
  vector3("tracker.volume_min", FIELD(pipeline.stereo.volume_min), closed(-10.0, 10.0));
  vector3("tracker.volume_max", FIELD(pipeline.stereo.volume_max), closed(-10.0, 10.0));
  real("tracker.accel_noise_q", FIELD(pipeline.stereo.tracker.accel_noise_q), positive(1000.0));
  real("tracker.gate_chi2", FIELD(pipeline.stereo.tracker.gate_chi2), positive(1000.0));
  real("tracker.view_gate_chi2", FIELD(pipeline.stereo.tracker.view_gate_chi2), positive(1000.0));
  milliseconds("tracker.max_silence_ms", FIELD(pipeline.stereo.tracker.max_silence_ns),
               positive(10000.0));
  real("tracker.init_speed_min", FIELD(pipeline.stereo.tracker.init_speed_min), positive(100.0));
  real("tracker.init_speed_max", FIELD(pipeline.stereo.tracker.init_speed_max), positive(100.0));
  real("tracker.min_approach_speed", FIELD(pipeline.stereo.tracker.min_approach_speed),
       closed(0.0, 100.0));
  real("tracker.measurement_floor_m", FIELD(pipeline.stereo.tracker.measurement_floor_m),
       closed(0.0, 1.0));
  real("tracker.tip_lead_m", FIELD(pipeline.stereo.tracker.tip_lead_m), closed(0.0, 1.0));
  real("tracker.view_accel_noise_q", FIELD(pipeline.stereo.tracker.view_accel_noise_q), positive(1000.0));
  real("tracker.floor_adapt_gain", FIELD(pipeline.stereo.tracker.floor_adapt_gain), closed(0.0, 1.0));
  integer("tracker.floor_settle_steps", FIELD(pipeline.stereo.tracker.floor_settle_steps), 0, 1000);
  real("tracker.floor_min_m", FIELD(pipeline.stereo.tracker.floor_min_m), closed(0.0, 1.0));
  real("tracker.floor_max_m", FIELD(pipeline.stereo.tracker.floor_max_m), closed(0.0, 1.0));
  real("tracker.tip_wobble_ratio", FIELD(pipeline.stereo.tracker.tip_wobble_ratio), closed(0.0, 10.0));
  integer("tracker.swing_start_measurements", FIELD(pipeline.stereo.tracker.swing_start_measurements), 3, 1000);
  real("tracker.swing_start_velocity_sigma", FIELD(pipeline.stereo.tracker.swing_start_velocity_sigma), positive(1000.0));
  integer("tracker.swing_hypotheses", FIELD(pipeline.stereo.tracker.swing_hypotheses), 1,
          static_cast<int>(rt::kMaxSwingHypotheses));
  real("tracker.swing_f_min_hz", FIELD(pipeline.stereo.tracker.swing_f_min_hz), positive(1000.0));
  real("tracker.swing_f_max_hz", FIELD(pipeline.stereo.tracker.swing_f_max_hz), positive(1000.0));
  real("tracker.swing_decay", FIELD(pipeline.stereo.tracker.swing_decay), closed(0.0, 1000.0));
  real("tracker.swing_q", FIELD(pipeline.stereo.tracker.swing_q), closed(0.0, 1e6));
  real("tracker.swing_sigma_m", FIELD(pipeline.stereo.tracker.swing_sigma_m), positive(1.0));
  real("tracker.swing_floor_m", FIELD(pipeline.stereo.tracker.swing_floor_m), closed(0.0, 1.0));
  real("tracker.swing_path_q", FIELD(pipeline.stereo.tracker.swing_path_q), closed(0.0, 1000.0));
  real("tracker.swing_floor_gain", FIELD(pipeline.stereo.tracker.swing_floor_gain), closed(0.0, 1.0));
  real("tracker.swing_floor_min_m", FIELD(pipeline.stereo.tracker.swing_floor_min_m), closed(0.0, 1.0));
  real("tracker.swing_variance_prior_dof", FIELD(pipeline.stereo.tracker.swing_variance_prior_dof), closed(0.0, 1e6));
  real("tracker.swing_variance_factor_min", FIELD(pipeline.stereo.tracker.swing_variance_factor_min), positive(1000.0));
  real("tracker.swing_variance_factor_max", FIELD(pipeline.stereo.tracker.swing_variance_factor_max), positive(1000.0));
  real("tracker.swing_noise_per_power", FIELD(pipeline.stereo.tracker.swing_noise_per_power), closed(0.0, 1e3));
  real("tracker.swing_power_gain", FIELD(pipeline.stereo.tracker.swing_power_gain), closed(0.0, 1.0));
  real("tracker.com_to_flight_m", FIELD(pipeline.stereo.tracker.com_to_flight_m), closed(0.0, 1.0));
  real("tracker.com_to_tip_m", FIELD(pipeline.stereo.tracker.com_to_tip_m), closed(0.0, 1.0));
  real("tracker.axis_prior_rad", FIELD(pipeline.stereo.tracker.axis_prior_rad), positive(3.2));
  real("tracker.axis_prior_min_rad", FIELD(pipeline.stereo.tracker.axis_prior_min_rad), positive(3.2));
  real("tracker.axis_prior_max_rad", FIELD(pipeline.stereo.tracker.axis_prior_max_rad), positive(3.2));
  real("tracker.wobble_adapt_gain", FIELD(pipeline.stereo.tracker.wobble_adapt_gain), closed(0.0, 1.0));
  real("tracker.image_axis_sigma_min_rad", FIELD(pipeline.stereo.tracker.image_axis_sigma_min_rad),
       closed(0.0, 10.0));

  thread("capture", FIELD(pipeline.capture));

  flag("roi.enabled", FIELD(pipeline.roi.enabled));
  roi_side("roi.width", FIELD(pipeline.roi.width));
  roi_side("roi.height", FIELD(pipeline.roi.height));
  real("roi.sigma_scale", FIELD(pipeline.roi.sigma_scale), positive(10.0));
  real("roi.margin_px", FIELD(pipeline.roi.margin_px), closed(0.0, 1000.0));
  integer("roi.lost_after_frames", FIELD(pipeline.roi.lost_after_frames), 1, 1000);

  milliseconds("pairing.max_wait_ms", FIELD(pipeline.pairing.max_wait_ns),
               closed(0.0, 1000.0));
  milliseconds("pairing.spin_ms", FIELD(pipeline.pairing.spin_ns), closed(0.0, 10.0));

  integer("shm.pool_slots", FIELD(pipeline.pool_slots), 4, 1024);
  text("shm.prefix", FIELD(pipeline.shm_prefix), shm_prefix_problem);
}

#undef FIELD

}  // namespace

std::span<const KeySpec> key_specs() {
  static const std::vector<KeySpec> specs = [] {
    build_specs();
    return std::move(g_building);
  }();
  return specs;
}

std::optional<Problem> cross_key_problem(const RunConfig& c) {
  const auto& scene = c.sim.scene;
  if (c.trigger.source != "sim" && c.cameras != "aravis") {
    return Problem{{"trigger.source", "cameras"},
                   "trigger.source " + c.trigger.source + " needs cameras: aravis (real cameras on the hardware line); cameras: " +
                       c.cameras + " expose on the simulated line (trigger.source: sim)"};
  }
  if (c.trigger.source == "gpio" && (c.trigger.gpio_chip.empty() || c.trigger.gpio_output_line.empty())) {
    return Problem{{"trigger.gpio.chip", "trigger.gpio.output_line", "trigger.source"},
                   "trigger.source gpio needs trigger.gpio.chip and trigger.gpio.output_line (dartcatch trigger list shows them)"};
  }
  if (c.trigger.pulse_width_us * 1e3 >= 1e9 / scene.fps) {
    return Problem{{"trigger.pulse_width_us", "sim.fps"},
                   "trigger.pulse_width_us (" + shortest(c.trigger.pulse_width_us) + ") must be shorter than the frame period at sim.fps " +
                       shortest(scene.fps)};
  }
  if (scene.speed_min > scene.speed_max) {
    return Problem{{"sim.speed_min", "sim.speed_max"},
                   "sim.speed_min (" + shortest(scene.speed_min) + ") must not exceed sim.speed_max (" +
                       shortest(scene.speed_max) + ")"};
  }
  const double period_ns = 1e9 / scene.fps;
  if (static_cast<double>(scene.exposure_ns) >= period_ns) {
    return Problem{{"sim.exposure_ns", "sim.fps"},
                   "sim.exposure_ns (" + std::to_string(scene.exposure_ns) +
                       ") must be shorter than the frame period at sim.fps " + shortest(scene.fps) + " (" +
                       shortest(period_ns) + " ns)"};
  }
  const auto& ids = c.can.ids;
  const std::pair<const char*, std::uint32_t> id_keys[] = {{"can.setpoint_id", ids.setpoint},
                                                          {"can.heartbeat_id", ids.heartbeat},
                                                          {"can.robot_status_id", ids.robot_status},
                                                          {"can.sim_clock_id", ids.sim_clock}};
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = i + 1; j < 4; ++j) {
      if (id_keys[i].second == id_keys[j].second) {
        return Problem{{id_keys[j].first, id_keys[i].first},
                       std::string(id_keys[j].first) + " (" + hex_id(id_keys[j].second) + ") must differ from " +
                           id_keys[i].first};
      }
    }
  }
  const auto& d = c.pipeline.detector;
  if (d.hue_min_deg >= d.hue_max_deg) {
    return Problem{{"detector.hue_min_deg", "detector.hue_max_deg"},
                   "detector.hue_min_deg (" + std::to_string(d.hue_min_deg) + ") must be below detector.hue_max_deg (" +
                       std::to_string(d.hue_max_deg) + ")"};
  }
  if (d.value_min >= d.value_max) {
    return Problem{{"detector.value_min", "detector.value_max"},
                   "detector.value_min (" + std::to_string(d.value_min) + ") must be below detector.value_max (" +
                       std::to_string(d.value_max) + ")"};
  }
  const auto& lists = c.pipeline.worker_cpus;
  if (lists.size() > static_cast<std::size_t>(c.pipeline.detector_workers)) {
    const std::string key = "detector.worker" + std::to_string(c.pipeline.detector_workers) + "_cpus";
    return Problem{{key, "detector.workers"}, key + ": there is no such worker (detector.workers is " +
                                                  std::to_string(c.pipeline.detector_workers) +
                                                  "; workers count from 0)"};
  }
  const auto& t = c.pipeline.stereo.tracker;
  if (t.floor_min_m > t.floor_max_m) {
    return Problem{{"tracker.floor_min_m", "tracker.floor_max_m"},
                   "tracker.floor_min_m (" + shortest(t.floor_min_m) + ") must not exceed tracker.floor_max_m (" +
                       shortest(t.floor_max_m) + ")"};
  }
  if (t.init_speed_min > t.init_speed_max) {
    return Problem{{"tracker.init_speed_min", "tracker.init_speed_max"},
                   "tracker.init_speed_min (" + shortest(t.init_speed_min) +
                       ") must not exceed tracker.init_speed_max (" + shortest(t.init_speed_max) + ")"};
  }
  const auto& s = c.pipeline.stereo;
  for (int i = 0; i < 3; ++i) {
    if (s.volume_min[i] >= s.volume_max[i]) {
      return Problem{{"tracker.volume_min", "tracker.volume_max"},
                     "tracker.volume_min must be below tracker.volume_max on every axis (axis " + std::to_string(i) +
                         ": " + shortest(s.volume_min[i]) + " >= " + shortest(s.volume_max[i]) + ")"};
    }
  }
  return std::nullopt;
}

}  // namespace dartcatch::tools::run_config_detail
