#include "trigger/gpio_chip.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "dartcatch/drivers/trigger/gpio_config_checks.hpp"

namespace dartcatch::trigger::gpio {

namespace {

std::string errno_text(int e) { return std::strerror(e); }

// "chips present: gpiochip0 [pinctrl] (32 lines), ..." for messages about a chip not found.
std::string present_chips() {
  const std::vector<std::string> paths = chip_paths();
  if (paths.empty())
    return "this host has no GPIO chips (no /dev/gpiochip*: no GPIO controller, or a kernel without the GPIO "
           "character device)";
  std::string out = "chips present:";
  for (const std::string& p : paths) {
    out += (out.back() == ':' ? " " : ", ");
    if (gpiod_chip* c = gpiod_chip_open(p.c_str())) {
      out += describe(c) + " (" + std::to_string(gpiod_chip_num_lines(c)) + " lines)";
      gpiod_chip_close(c);
    } else {
      out += p + " (cannot open: " + errno_text(errno) + ")";
    }
  }
  return out;
}

std::string open_error(const std::string& path, int e) {
  if (e == ENOENT) return path + " does not exist; " + present_chips();
  if (e == EACCES || e == EPERM)
    return "cannot open " + path + ": " + errno_text(e) + " (the user needs read/write access to /dev/gpiochip*: a udev rule or group)";
  return "cannot open " + path + ": " + errno_text(e);
}

std::string named_lines(gpiod_chip* chip) {
  std::string out;
  int shown = 0;
  const unsigned n = gpiod_chip_num_lines(chip);
  for (unsigned i = 0; i < n; ++i) {
    gpiod_line* line = gpiod_chip_get_line(chip, i);
    const char* name = line != nullptr ? gpiod_line_name(line) : nullptr;
    if (name == nullptr || *name == '\0') continue;
    if (shown == 16) { out += ", ..."; break; }
    out += (shown++ == 0 ? "" : ", ") + std::string(name);
  }
  const std::string range = n == 0 ? "none" : "0-" + std::to_string(n - 1);
  if (out.empty()) return "its lines have no names; give an offset, " + range;
  return "its named lines: " + out + "; offsets " + range;
}

Result<void> busy_or_failed(gpiod_chip* chip, gpiod_line* line, int e, const char* as) {
  const std::string what = describe(chip) + " " + describe(line);
  if (e == EBUSY) {
    gpiod_line_update(line);
    const char* consumer = gpiod_line_consumer(line);
    const std::string by = consumer != nullptr && *consumer != '\0' ? "'" + std::string(consumer) + "'" : "an unnamed consumer";
    const char* dir = gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT ? "output" : "input";
    return fail("gpio: " + what + " is in use by " + by + " (as an " + dir + "); stop it or configure another line");
  }
  return fail("gpio: requesting " + what + " as " + as + " failed: " + errno_text(e));
}

}  // namespace

std::vector<std::string> chip_paths() {
  std::vector<std::pair<unsigned long, std::string>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("gpiochip", 0) != 0 || name.size() == 8) continue;
    if (!std::all_of(name.begin() + 8, name.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    found.emplace_back(std::stoul(name.substr(8)), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> paths;
  for (auto& f : found) paths.push_back(std::move(f.second));
  return paths;
}

std::string describe(gpiod_chip* chip) {
  const char* label = gpiod_chip_label(chip);
  return std::string(gpiod_chip_name(chip)) + (label != nullptr && *label != '\0' ? " [" + std::string(label) + "]" : "");
}

std::string describe(gpiod_line* line) {
  const char* name = gpiod_line_name(line);
  return "line " + std::to_string(gpiod_line_offset(line)) +
         (name != nullptr && *name != '\0' ? " '" + std::string(name) + "'" : "");
}

Result<Chip> open_chip(const std::string& text) {
  auto spec = parse_gpio_chip_spec(text);
  if (!spec) return std::unexpected(spec.error());
  if (!spec->path.empty()) {
    gpiod_chip* chip = gpiod_chip_open(spec->path.c_str());
    if (chip == nullptr) return fail("gpio: chip '" + text + "': " + open_error(spec->path, errno));
    return Chip(chip);
  }
  std::vector<std::string> matches;
  std::string unopened;
  Chip found;
  for (const std::string& p : chip_paths()) {
    Chip c(gpiod_chip_open(p.c_str()));
    if (!c) {
      unopened += "; " + p + " could not be opened (" + errno_text(errno) + ")";
      continue;
    }
    const char* label = gpiod_chip_label(c.get());
    if (label == nullptr || spec->label != label) continue;
    matches.push_back(gpiod_chip_name(c.get()));
    if (!found) found = std::move(c);
  }
  if (matches.size() > 1)
    return fail("gpio: chip label '" + text + "' is on " + matches[0] + " and " + matches[1] + ": name the chip by gpiochipN instead");
  if (!found) return fail("gpio: no chip named or labelled '" + text + "'; " + present_chips() + unopened);
  return found;
}

Result<gpiod_line*> find_line(gpiod_chip* chip, const std::string& text, const char* role) {
  auto spec = parse_gpio_line_spec(text, role);
  if (!spec) return std::unexpected(spec.error());
  if (spec->by_offset) {
    const unsigned n = gpiod_chip_num_lines(chip);
    if (spec->offset >= n)
      return fail(std::string("gpio: ") + role + ": offset " + std::to_string(spec->offset) + " is not on " + describe(chip) +
                  ", which has " + std::to_string(n) + " lines" + (n > 0 ? " (0-" + std::to_string(n - 1) + ")" : ""));
    gpiod_line* line = gpiod_chip_get_line(chip, spec->offset);
    if (line == nullptr)
      return fail(std::string("gpio: ") + role + ": " + describe(chip) + " line " + text + ": " + errno_text(errno));
    return line;
  }
  errno = 0;
  gpiod_line* line = gpiod_chip_find_line(chip, spec->name.c_str());
  if (line == nullptr) {
    if (errno != 0 && errno != ENOENT)
      return fail(std::string("gpio: ") + role + ": looking for line '" + spec->name + "' on " + describe(chip) + ": " + errno_text(errno));
    return fail(std::string("gpio: ") + role + ": no line named '" + spec->name + "' on " + describe(chip) + " (" + named_lines(chip) + ")");
  }
  return line;
}

Result<void> request_output(gpiod_chip* chip, gpiod_line* line, const std::string& consumer) {
  if (gpiod_line_request_output(line, consumer.c_str(), 0) == 0) return {};
  return busy_or_failed(chip, line, errno, "an output");
}

Result<void> request_rising_edges(gpiod_chip* chip, gpiod_line* line, const std::string& consumer) {
  if (gpiod_line_request_rising_edge_events(line, consumer.c_str()) == 0) return {};
  return busy_or_failed(chip, line, errno, "an input with rising-edge events");
}

}  // namespace dartcatch::trigger::gpio
