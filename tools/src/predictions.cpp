#include "dartcatch/tools/predictions.hpp"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>

namespace dartcatch::tools {

Result<void> write_predictions(const std::filesystem::path& file, const std::vector<PredictionRow>& rows) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (f == nullptr) return fail(file.string() + ": cannot open for writing");
  std::fprintf(f, "%s\n", kPredictionsHeader);
  for (const PredictionRow& r : rows) {
    std::fprintf(f, "%lld,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%lld,%d\n", static_cast<long long>(r.t_ns), r.track, r.x,
                 r.y, r.cov_xx, r.cov_xy, r.cov_yy, static_cast<long long>(r.t_impact_ns), r.n_meas);
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) return fail(file.string() + ": write failed");
  return {};
}

namespace {
template <class T>
bool parse_field(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && !text.empty();
}
}  // namespace

Result<std::vector<PredictionRow>> read_predictions(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return fail(file.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != kPredictionsHeader) {
    return fail(file.string() + ":1: expected header '" + std::string(kPredictionsHeader) + "'");
  }
  static constexpr const char* kColumns[] = {"t_ns", "track", "x", "y", "cov_xx", "cov_xy", "cov_yy", "t_impact_ns", "n_meas"};
  std::vector<PredictionRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::string_view fields[9];
    std::size_t n = 0, start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      if (n < 9) fields[n] = std::string_view(line).substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      ++n;
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    const std::string where = file.string() + ":" + std::to_string(line_no) + ": ";
    if (n != 9) return fail(where + "expected 9 columns, found " + std::to_string(n));
    PredictionRow r;
    bool ok[9] = {parse_field(fields[0], r.t_ns),   parse_field(fields[1], r.track),  parse_field(fields[2], r.x),
                  parse_field(fields[3], r.y),      parse_field(fields[4], r.cov_xx), parse_field(fields[5], r.cov_xy),
                  parse_field(fields[6], r.cov_yy), parse_field(fields[7], r.t_impact_ns), parse_field(fields[8], r.n_meas)};
    for (int c = 0; c < 9; ++c) {
      if (!ok[c]) return fail(where + "column " + kColumns[c] + ": bad number '" + std::string(fields[c]) + "'");
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace dartcatch::tools
