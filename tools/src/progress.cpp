#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace dartcatch::tools {

Progress::Progress(std::string what) : what_(std::move(what)), tty_(isatty(STDERR_FILENO) == 1) {}

void Progress::operator()(std::size_t done, std::size_t total) {
  if (total == 0) return;
  if (tty_) {
    if (done == total || done - last_done_ >= total / 200 + 1) {
      std::fprintf(stderr, "\r%s %zu/%zu", what_.c_str(), done, total);
      if (done == total) std::fputc('\n', stderr);
      last_done_ = done;
    }
    return;
  }
  const int tenth = static_cast<int>(10 * done / total);
  if (tenth != last_tenth_) {
    last_tenth_ = tenth;
    std::fprintf(stderr, "%s %zu/%zu (%d %%)\n", what_.c_str(), done, total, tenth * 10);
  }
}

}  // namespace dartcatch::tools
