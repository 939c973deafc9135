// OpenCV FileStorage YAML calibrations (DIR/calib/<cam>.yaml).
#include "recording/calibration_io.hpp"

#include <Eigen/LU>
#include <cmath>
#include <string_view>
#include <vector>

#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/drivers/yaml_subset.hpp"
#include "recording/text_io.hpp"

namespace dartcatch {

namespace recording_detail {

std::optional<std::string> calibration_problem(const CameraCalibration& cal) {
  if (cal.image_width <= 0 || cal.image_height <= 0) {
    return "image size " + std::to_string(cal.image_width) + "x" + std::to_string(cal.image_height) +
           " must be positive";
  }
  if (!cal.camera_matrix.allFinite() || !cal.rotation.allFinite() || !cal.translation.allFinite()) {
    return std::string("non-finite value in a matrix");
  }
  for (const double d : cal.distortion) {
    if (!std::isfinite(d)) return std::string("non-finite distortion coefficient");
  }
  const Eigen::Matrix3d& k = cal.camera_matrix;
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0)) return std::string("camera_matrix: fx and fy must be positive");
  // The camera model reads fx, skew, cx, fy, cy; anything else would be silently ignored.
  if (k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    return std::string("camera_matrix: bottom rows must be [0 fy cy; 0 0 1]");
  }
  constexpr double kTolerance = 1e-6;
  const Eigen::Matrix3d& r = cal.rotation;
  const double orthonormality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality > kTolerance) {
    return "rotation is not orthonormal (max |R^T R - I| = " + format_double(orthonormality) + ")";
  }
  const double det = r.determinant();
  if (std::abs(det - 1.0) > kTolerance) return "rotation has determinant " + format_double(det) + ", expected +1";
  return std::nullopt;
}

}  // namespace recording_detail

namespace {

using recording_detail::at;

struct MatrixData {
  int rows = 0;
  int cols = 0;
  std::vector<double> data;  // row-major
};

class CalibrationParser {
 public:
  CalibrationParser(const YamlNode& root, const std::filesystem::path& file) : root_(root), file_(file) {}

  Result<const YamlNode*> require(const YamlNode& map, std::string_view key) const {
    const YamlNode* node = map.find(key);
    if (node == nullptr) return fail(at(file_, map.line, "missing key '" + std::string(key) + "'"));
    return node;
  }

  Result<int> positive_int(std::string_view key) const {
    auto node = require(root_, key);
    if (!node) return std::unexpected(node.error());
    const auto value = (*node)->kind == YamlNode::Kind::scalar ? recording_detail::parse_int((*node)->scalar)
                                                                : std::nullopt;
    if (!value || *value <= 0) {
      return fail(at(file_, (*node)->line, std::string(key) + ": expected a positive integer, got '" +
                                               (*node)->scalar + "'"));
    }
    return *value;
  }

  // An OpenCV matrix node; OpenCV writes data as floats even for dt f, so both read as double.
  Result<MatrixData> matrix(std::string_view key) const {
    auto found = require(root_, key);
    if (!found) return std::unexpected(found.error());
    const YamlNode& node = **found;
    const std::string name(key);
    if (node.kind != YamlNode::Kind::mapping) {
      return fail(at(file_, node.line, name + ": expected an opencv-matrix, got " +
                                           yaml_kind_name(node.kind)));
    }
    if (!node.tag.empty() && node.tag != "opencv-matrix") {
      return fail(at(file_, node.line, name + ": unexpected tag '!!" + node.tag + "', expected '!!opencv-matrix'"));
    }
    MatrixData m;
    const std::pair<std::string_view, int*> dims[] = {{"rows", &m.rows}, {"cols", &m.cols}};
    for (const auto& [field, out] : dims) {
      auto entry = require(node, field);
      if (!entry) return std::unexpected(entry.error());
      const auto value = recording_detail::parse_int((*entry)->scalar);
      if ((*entry)->kind != YamlNode::Kind::scalar || !value || *value <= 0) {
        return fail(at(file_, (*entry)->line, name + ": bad " + std::string(field) + " '" + (*entry)->scalar + "'"));
      }
      *out = *value;
    }
    auto dt = require(node, "dt");
    if (!dt) return std::unexpected(dt.error());
    if ((*dt)->scalar != "d" && (*dt)->scalar != "f") {
      return fail(at(file_, (*dt)->line, name + ": unsupported dt '" + (*dt)->scalar + "', expected d or f"));
    }
    auto data = require(node, "data");
    if (!data) return std::unexpected(data.error());
    if ((*data)->kind != YamlNode::Kind::sequence) {
      return fail(at(file_, (*data)->line, name + ": data must be a [ ... ] list"));
    }
    const std::size_t count = static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols);
    if ((*data)->children.size() != count) {
      return fail(at(file_, (*data)->line, name + ": data has " + std::to_string((*data)->children.size()) +
                                               " values, rows x cols = " + std::to_string(count)));
    }
    for (const YamlNode& item : (*data)->children) {
      std::string_view text = item.scalar;
      if (!text.empty() && text.front() == '+') text.remove_prefix(1);  // from_chars refuses '+'
      const auto value = item.quoted ? std::nullopt : recording_detail::parse_double(text);
      if (!value) return fail(at(file_, item.line, name + ": bad number '" + item.scalar + "'"));
      m.data.push_back(*value);
    }
    return m;
  }

  std::string shape_error(std::string_view key, const MatrixData& m, std::string_view expected) const {
    const YamlNode* node = root_.find(key);
    return at(file_, node != nullptr ? node->line : 0,
              std::string(key) + ": expected a " + std::string(expected) + " matrix, got " +
                  std::to_string(m.rows) + "x" + std::to_string(m.cols));
  }

  const YamlNode& root() const { return root_; }

 private:
  const YamlNode& root_;
  const std::filesystem::path& file_;
};

Result<CameraCalibration> parse_calibration(const std::filesystem::path& file) {
  auto text = recording_detail::read_file(file);
  if (!text) return std::unexpected(text.error());
  auto root = parse_yaml_subset(*text, file);
  if (!root) return std::unexpected(root.error());
  const CalibrationParser p(*root, file);

  CameraCalibration cal;
  auto width = p.positive_int("image_width");
  if (!width) return std::unexpected(width.error());
  auto height = p.positive_int("image_height");
  if (!height) return std::unexpected(height.error());
  cal.image_width = *width;
  cal.image_height = *height;

  auto k = p.matrix("camera_matrix");
  if (!k) return std::unexpected(k.error());
  if (k->rows != 3 || k->cols != 3) return fail(p.shape_error("camera_matrix", *k, "3x3"));
  auto dist = p.matrix("distortion_coefficients");
  if (!dist) return std::unexpected(dist.error());
  if (!((dist->rows == 1 && dist->cols == 5) || (dist->rows == 5 && dist->cols == 1))) {
    return fail(p.shape_error("distortion_coefficients", *dist, "1x5 (or 5x1)"));
  }
  auto rot = p.matrix("rotation");
  if (!rot) return std::unexpected(rot.error());
  if (rot->rows != 3 || rot->cols != 3) return fail(p.shape_error("rotation", *rot, "3x3"));
  auto trans = p.matrix("translation");
  if (!trans) return std::unexpected(trans.error());
  if (trans->rows != 3 || trans->cols != 1) return fail(p.shape_error("translation", *trans, "3x1"));

  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      cal.camera_matrix(r, c) = k->data[static_cast<std::size_t>(r * 3 + c)];
      cal.rotation(r, c) = rot->data[static_cast<std::size_t>(r * 3 + c)];
    }
    cal.translation(r) = trans->data[static_cast<std::size_t>(r)];
  }
  for (std::size_t i = 0; i < 5; ++i) cal.distortion[i] = dist->data[i];

  if (auto problem = recording_detail::calibration_problem(cal)) {
    // Point at the matrix the problem is about, so the message carries a useful line.
    const char* key = problem->starts_with("rotation") ? "rotation"
                      : problem->starts_with("camera_matrix") ? "camera_matrix"
                      : "image_width";
    const YamlNode* node = p.root().find(key);
    return fail(at(file, node != nullptr ? node->line : 0, *problem));
  }
  return cal;
}

void append_matrix(std::string& out, const char* key, int rows, int cols, const double* row_major) {
  out += key;
  out += ": !!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " + std::to_string(cols) +
         "\n   dt: d\n   data: [ ";
  const int count = rows * cols;
  for (int i = 0; i < count; ++i) {
    out += recording_detail::format_double(row_major[i]);
    if (i + 1 < count) out += (i % 4 == 3) ? ",\n       " : ", ";
  }
  out += " ]\n";
}

}  // namespace

Result<CameraCalibration> read_calibration(const std::filesystem::path& file) {
  try {
    return parse_calibration(file);
  } catch (const std::exception& e) {
    return fail(at(file, 0, std::string("unexpected failure: ") + e.what()));
  }
}

Result<void> write_calibration(const std::filesystem::path& file, const CameraCalibration& cal) {
  if (auto problem = recording_detail::calibration_problem(cal)) {
    return fail(at(file, 0, "refusing to write an invalid calibration: " + *problem));
  }
  try {
    std::string out = "%YAML:1.0\n---\n";
    out += "image_width: " + std::to_string(cal.image_width) + "\n";
    out += "image_height: " + std::to_string(cal.image_height) + "\n";
    // Eigen stores column-major; OpenCV data lists are row-major.
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> k = cal.camera_matrix;
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r = cal.rotation;
    append_matrix(out, "camera_matrix", 3, 3, k.data());
    append_matrix(out, "distortion_coefficients", 1, 5, cal.distortion.data());
    append_matrix(out, "rotation", 3, 3, r.data());
    append_matrix(out, "translation", 3, 1, cal.translation.data());
    return recording_detail::write_file(file, out);
  } catch (const std::exception& e) {
    return fail(at(file, 0, std::string("unexpected failure: ") + e.what()));
  }
}

}  // namespace dartcatch
