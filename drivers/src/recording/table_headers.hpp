#pragma once
// Header lines of the recording's CSV files (the column order is part of the format).
#include <string_view>
#include <vector>

namespace dartcatch::recording_detail {

inline const std::vector<std::string_view>& triggers_header() {
  static const std::vector<std::string_view> header{"seq", "t_ns"};
  return header;
}
inline const std::vector<std::string_view>& frames_header() {
  static const std::vector<std::string_view> header{"seq", "t_ns", "roi_x", "roi_y", "width", "height", "status", "file"};
  return header;
}
inline const std::vector<std::string_view>& truth_header() {
  static const std::vector<std::string_view> header{"throw", "seq", "t_ns", "com_x", "com_y", "com_z", "tip_x",
                                                    "tip_y", "tip_z", "tail_x", "tail_y", "tail_z"};
  return header;
}
inline const std::vector<std::string_view>& impacts_header() {
  static const std::vector<std::string_view> header{"throw", "t_ns", "x", "y"};
  return header;
}

}  // namespace dartcatch::recording_detail
