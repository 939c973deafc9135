#pragma once
// Progress on stderr for anything that runs more than a few seconds: an in-place counter on a
// terminal, a line per 10 % otherwise (CI logs).
#include <cstddef>
#include <string>

namespace dartcatch::tools {

class Progress {
 public:
  explicit Progress(std::string what);
  void operator()(std::size_t done, std::size_t total);

 private:
  std::string what_;
  bool tty_;
  int last_tenth_ = -1;
  std::size_t last_done_ = 0;
};

}  // namespace dartcatch::tools
