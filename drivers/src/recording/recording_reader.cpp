// read_recording / load_frame: every file and line of a recording is checked before use.
#include <string>

#include "dartcatch/drivers/recording.hpp"
#include "recording/csv_reader.hpp"
#include "recording/manifest.hpp"
#include "recording/table_headers.hpp"
#include "recording/text_io.hpp"

namespace dartcatch {

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::ok: return "ok";
    case FrameStatus::incomplete: return "incomplete";
    case FrameStatus::missing: return "missing";
  }
  return "?";
}

namespace {

using namespace recording_detail;
namespace fs = std::filesystem;

std::optional<FrameStatus> parse_status(std::string_view text) {
  if (text == "ok") return FrameStatus::ok;
  if (text == "incomplete") return FrameStatus::incomplete;
  if (text == "missing") return FrameStatus::missing;
  return std::nullopt;
}

// Tracks the "seq strictly increasing" rule of each file.
class SeqOrder {
 public:
  std::optional<std::string> check(std::int64_t seq) {
    if (previous_ && seq <= *previous_) {
      return "seq " + std::to_string(seq) + " does not increase (previous " + std::to_string(*previous_) + ")";
    }
    previous_ = seq;
    return std::nullopt;
  }

 private:
  std::optional<std::int64_t> previous_;
};

// std::expected has no "try" operator; this keeps the column-by-column parsing readable.
#define DC_TRY_ASSIGN(target, expr)                                 \
  do {                                                              \
    auto dc_result_ = (expr);                                       \
    if (!dc_result_) return std::unexpected(dc_result_.error());    \
    (target) = *dc_result_;                                         \
  } while (false)

Result<std::vector<TriggerRow>> read_triggers(const fs::path& file) {
  auto table = read_csv(file, triggers_header());
  if (!table) return std::unexpected(table.error());
  std::vector<TriggerRow> rows;
  SeqOrder order;
  for (const CsvRow& row : table->rows) {
    const CsvFields f(*table, row, triggers_header());
    TriggerRow out;
    DC_TRY_ASSIGN(out.seq, f.int64(0));
    DC_TRY_ASSIGN(out.t_ns, f.int64(1));
    if (auto problem = order.check(out.seq)) return fail(f.error(0, *problem));
    rows.push_back(out);
  }
  return rows;
}

// A file name must stay inside DIR/<cam>/ so a recording cannot point at arbitrary files.
bool stays_inside(std::string_view file) {
  const fs::path p(file);
  if (p.is_absolute() || p.has_root_name()) return false;
  for (const fs::path& part : p) {
    if (part == "..") return false;
  }
  return true;
}

Result<std::vector<FrameRow>> read_frames(const fs::path& dir, const std::string& camera,
                                          const CameraCalibration& cal) {
  const fs::path file = dir / camera / "frames.csv";
  auto table = read_csv(file, frames_header());
  if (!table) return std::unexpected(table.error());
  std::vector<FrameRow> rows;
  SeqOrder order;
  for (const CsvRow& row : table->rows) {
    const CsvFields f(*table, row, frames_header());
    FrameRow out;
    out.line = row.line;
    DC_TRY_ASSIGN(out.seq, f.int64(0));
    DC_TRY_ASSIGN(out.t_ns, f.int64(1));
    DC_TRY_ASSIGN(out.roi_x, f.integer(2));
    DC_TRY_ASSIGN(out.roi_y, f.integer(3));
    DC_TRY_ASSIGN(out.width, f.integer(4));
    DC_TRY_ASSIGN(out.height, f.integer(5));
    if (auto problem = order.check(out.seq)) return fail(f.error(0, *problem));
    for (std::size_t column = 2; column <= 3; ++column) {
      const int value = column == 2 ? out.roi_x : out.roi_y;
      // An odd offset would shift the Bayer phase: the window's (0,0) would no longer be R.
      if (value < 0 || value % 2 != 0) {
        return fail(f.error(column, "must be even and >= 0, got " + std::to_string(value)));
      }
    }
    if (out.width <= 0) return fail(f.error(4, "must be > 0, got " + std::to_string(out.width)));
    if (out.height <= 0) return fail(f.error(5, "must be > 0, got " + std::to_string(out.height)));
    if (static_cast<std::int64_t>(out.roi_x) + out.width > cal.image_width ||
        static_cast<std::int64_t>(out.roi_y) + out.height > cal.image_height) {
      return fail(f.error("ROI " + std::to_string(out.width) + "x" + std::to_string(out.height) + " at (" +
                          std::to_string(out.roi_x) + "," + std::to_string(out.roi_y) +
                          ") does not fit the calibrated image " + std::to_string(cal.image_width) + "x" +
                          std::to_string(cal.image_height)));
    }
    const auto status = parse_status(f.text(6));
    if (!status) {
      return fail(f.error(6, "bad status '" + std::string(f.text(6)) + "', expected ok, incomplete or missing"));
    }
    out.status = *status;
    out.file = std::string(f.text(7));
    if (out.status == FrameStatus::missing) {
      if (!out.file.empty()) return fail(f.error(7, "a missing frame has no file, got '" + out.file + "'"));
    } else {
      if (out.file.empty()) return fail(f.error(7, std::string("a frame with status ") + to_string(out.status) + " must name a file"));
      if (!stays_inside(out.file)) return fail(f.error(7, "file '" + out.file + "' must be a path inside " + camera + "/"));
      if (!regular_file_exists(dir / camera / out.file)) {
        return fail(f.error(7, "file '" + out.file + "' not found (" + (dir / camera / out.file).string() + ")"));
      }
    }
    rows.push_back(std::move(out));
  }
  return rows;
}

Result<std::vector<TruthRow>> read_truth(const fs::path& file) {
  std::vector<TruthRow> rows;
  if (file_absent(file)) return rows;  // optional file
  auto table = read_csv(file, truth_header());
  if (!table) return std::unexpected(table.error());
  SeqOrder order;
  for (const CsvRow& row : table->rows) {
    const CsvFields f(*table, row, truth_header());
    TruthRow out;
    DC_TRY_ASSIGN(out.throw_id, f.integer(0));
    DC_TRY_ASSIGN(out.seq, f.int64(1));
    DC_TRY_ASSIGN(out.t_ns, f.int64(2));
    Eigen::Vector3d* points[] = {&out.com, &out.tip, &out.tail};
    for (std::size_t p = 0; p < 3; ++p) {
      for (std::size_t axis = 0; axis < 3; ++axis) {
        double value = 0.0;
        DC_TRY_ASSIGN(value, f.real(3 + 3 * p + axis));
        (*points[p])(static_cast<Eigen::Index>(axis)) = value;
      }
    }
    if (auto problem = order.check(out.seq)) return fail(f.error(1, *problem));
    rows.push_back(out);
  }
  return rows;
}

Result<std::vector<ImpactRow>> read_impacts(const fs::path& file) {
  std::vector<ImpactRow> rows;
  if (file_absent(file)) return rows;  // optional file
  auto table = read_csv(file, impacts_header());
  if (!table) return std::unexpected(table.error());
  for (const CsvRow& row : table->rows) {
    const CsvFields f(*table, row, impacts_header());
    ImpactRow out;
    DC_TRY_ASSIGN(out.throw_id, f.integer(0));
    DC_TRY_ASSIGN(out.t_ns, f.int64(1));
    DC_TRY_ASSIGN(out.x, f.real(2));
    DC_TRY_ASSIGN(out.y, f.real(3));
    rows.push_back(out);
  }
  return rows;
}

#undef DC_TRY_ASSIGN

Result<Recording> read_all(const fs::path& dir) {
  auto manifest = read_manifest(dir / "recording.yaml");
  if (!manifest) return std::unexpected(manifest.error());
  Recording rec;
  rec.version = manifest->version;
  rec.exposure_ns = manifest->exposure_ns;
  for (const std::string& name : manifest->cameras) {
    RecordingCamera camera;
    camera.name = name;
    auto cal = read_calibration(dir / "calib" / (name + ".yaml"));
    if (!cal) return std::unexpected(cal.error());
    camera.calibration = *cal;
    auto frames = read_frames(dir, name, camera.calibration);
    if (!frames) return std::unexpected(frames.error());
    camera.frames = std::move(*frames);
    rec.cameras.push_back(std::move(camera));
  }
  auto triggers = read_triggers(dir / "triggers.csv");
  if (!triggers) return std::unexpected(triggers.error());
  rec.triggers = std::move(*triggers);
  auto truth = read_truth(dir / "truth.csv");
  if (!truth) return std::unexpected(truth.error());
  rec.truth = std::move(*truth);
  auto impacts = read_impacts(dir / "impacts.csv");
  if (!impacts) return std::unexpected(impacts.error());
  rec.impacts = std::move(*impacts);
  return rec;
}

}  // namespace

Result<Recording> read_recording(const fs::path& dir) {
  try {
    return read_all(dir);
  } catch (const std::exception& e) {
    return fail(at(dir, 0, std::string("unexpected failure reading the recording: ") + e.what()));
  }
}

Result<BayerImage> load_frame(const fs::path& dir, const RecordingCamera& camera, const FrameRow& row) {
  const fs::path frames_file = dir / camera.name / "frames.csv";
  const std::string where = "frame seq " + std::to_string(row.seq) + ": ";
  if (row.status == FrameStatus::missing) {
    return fail(at(frames_file, row.line, where + "status missing: there is no image to load"));
  }
  if (row.file.empty() || !stays_inside(row.file)) {
    return fail(at(frames_file, row.line, where + "bad file name '" + row.file + "'"));
  }
  try {
    auto image = read_pgm(dir / camera.name / row.file);
    if (!image) return fail(at(frames_file, row.line, where + image.error().message));
    if (image->width != row.width || image->height != row.height) {
      return fail(at(frames_file, row.line,
                     where + (dir / camera.name / row.file).string() + ": PGM is " + std::to_string(image->width) +
                         "x" + std::to_string(image->height) + " but the row says " + std::to_string(row.width) +
                         "x" + std::to_string(row.height)));
    }
    image->offset_x = row.roi_x;
    image->offset_y = row.roi_y;
    return image;
  } catch (const std::exception& e) {
    return fail(at(frames_file, row.line, where + "unexpected failure: " + e.what()));
  }
}

}  // namespace dartcatch
