#pragma once
// A gpio-sim chip for one test, made through configfs (/sys/kernel/config/gpio-sim) and removed
// again when it goes out of scope; plus the sysfs files gpio-sim gives per line:
//   sim_gpioN/value  the level of the line (an output's driven value)
//   sim_gpioN/pull   "pull-up"/"pull-down": drives an input from outside, making edge events
// and a line request through the kernel's own uAPI (not libgpiod), to hold a line as another
// program would.
#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace dcvm {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string s;
  std::getline(in, s);
  return s;
}

inline void write_text(const std::string& path, const std::string& text) {
  const int fd = open(path.c_str(), O_WRONLY);
  if (fd < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  const ssize_t n = write(fd, text.data(), text.size());
  const int e = errno;
  close(fd);
  if (n != static_cast<ssize_t>(text.size())) throw std::runtime_error("cannot write '" + text + "' to " + path + ": " + std::strerror(e));
}

class GpioSimChip {
 public:
  // One bank with line_names.size() lines; "" leaves a line unnamed.
  GpioSimChip(const std::string& dir_name, const std::string& label, const std::vector<std::string>& line_names)
      : dir_("/sys/kernel/config/gpio-sim/" + dir_name), lines_(line_names.size()) {
    mk(dir_);
    mk(dir_ + "/bank0");
    write_text(dir_ + "/bank0/num_lines", std::to_string(lines_));
    write_text(dir_ + "/bank0/label", label);
    for (std::size_t i = 0; i < lines_; ++i) {
      if (line_names[i].empty()) continue;
      const std::string line = dir_ + "/bank0/line" + std::to_string(i);
      mk(line);
      named_.push_back(line);
      write_text(line + "/name", line_names[i]);
    }
    write_text(dir_ + "/live", "1");
    chip_name_ = read_text(dir_ + "/bank0/chip_name");
    sysfs_ = "/sys/devices/platform/" + read_text(dir_ + "/dev_name") + "/" + chip_name_;
  }
  ~GpioSimChip() {
    try {
      write_text(dir_ + "/live", "0");
    } catch (const std::exception&) {
    }
    for (const std::string& line : named_) rmdir(line.c_str());
    rmdir((dir_ + "/bank0").c_str());
    rmdir(dir_.c_str());
  }
  GpioSimChip(const GpioSimChip&) = delete;
  GpioSimChip& operator=(const GpioSimChip&) = delete;

  const std::string& chip_name() const { return chip_name_; }  // gpiochipN
  std::string dev_path() const { return "/dev/" + chip_name_; }
  std::string value_file(unsigned offset) const { return sysfs_ + "/sim_gpio" + std::to_string(offset) + "/value"; }
  std::string pull_file(unsigned offset) const { return sysfs_ + "/sim_gpio" + std::to_string(offset) + "/pull"; }

 private:
  static void mk(const std::string& path) {
    if (mkdir(path.c_str(), 0755) != 0) throw std::runtime_error("mkdir " + path + ": " + std::strerror(errno));
  }
  std::string dir_;
  std::size_t lines_;
  std::vector<std::string> named_;
  std::string chip_name_;
  std::string sysfs_;
};

// Holds one line through GPIO_V2_GET_LINE_IOCTL until destroyed, as another process would.
class LineHolder {
 public:
  LineHolder(const std::string& chip_path, unsigned offset, const char* consumer, bool output) {
    const int chip = open(chip_path.c_str(), O_RDWR | O_CLOEXEC);
    if (chip < 0) throw std::runtime_error("open " + chip_path + ": " + std::strerror(errno));
    gpio_v2_line_request req{};
    req.offsets[0] = offset;
    req.num_lines = 1;
    std::strncpy(req.consumer, consumer, sizeof req.consumer - 1);
    req.config.flags = output ? GPIO_V2_LINE_FLAG_OUTPUT : GPIO_V2_LINE_FLAG_INPUT;
    const int r = ioctl(chip, GPIO_V2_GET_LINE_IOCTL, &req);
    const int e = errno;
    close(chip);
    if (r < 0) throw std::runtime_error("GPIO_V2_GET_LINE_IOCTL on " + chip_path + ": " + std::strerror(e));
    fd_ = req.fd;
  }
  ~LineHolder() { close(fd_); }
  LineHolder(const LineHolder&) = delete;
  LineHolder& operator=(const LineHolder&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace dcvm
