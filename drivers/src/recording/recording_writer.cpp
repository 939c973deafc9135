// RecordingWriter: frames go to disk as they arrive, the metadata files on finish().
// It refuses anything read_recording would reject, so a written recording always reads back.
#include <cmath>
#include <cstdio>
#include <string>

#include "dartcatch/drivers/recording.hpp"
#include "recording/calibration_io.hpp"
#include "recording/csv_reader.hpp"
#include "recording/manifest.hpp"
#include "recording/table_headers.hpp"
#include "recording/text_io.hpp"

namespace dartcatch {

namespace {

using namespace recording_detail;
namespace fs = std::filesystem;

std::string frame_file_name(std::int64_t seq) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%08lld.pgm", static_cast<long long>(seq));
  return buffer;
}

std::string seq_problem(std::int64_t seq, std::int64_t previous) {
  return "seq " + std::to_string(seq) + " does not increase (previous " + std::to_string(previous) + ")";
}

bool all_finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

Result<RecordingWriter> RecordingWriter::create(const fs::path& dir, const std::vector<std::string>& camera_names,
                                                const std::vector<CameraCalibration>& calibrations,
                                                std::int64_t exposure_ns) {
  if (auto problem = camera_names_problem(camera_names)) return fail(at(dir, 0, *problem));
  if (calibrations.size() != camera_names.size()) {
    return fail(at(dir, 0, std::to_string(camera_names.size()) + " cameras but " +
                               std::to_string(calibrations.size()) + " calibrations"));
  }
  if (exposure_ns < 0) return fail(at(dir, 0, "exposure_ns must be >= 0"));
  for (std::size_t i = 0; i < calibrations.size(); ++i) {
    if (auto problem = calibration_problem(calibrations[i])) {
      return fail(at(dir, 0, "calibration of " + camera_names[i] + ": " + *problem));
    }
  }
  std::error_code ec;
  // Never mix a new recording into an old one: the directory must be new or empty.
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) return fail(at(dir, 0, "exists and is not a directory"));
    if (!fs::is_empty(dir, ec) || ec) return fail(at(dir, 0, "directory exists and is not empty"));
  }
  for (const fs::path& sub : [&] {
         std::vector<fs::path> subs{dir, dir / "calib"};
         for (const std::string& name : camera_names) subs.push_back(dir / name);
         return subs;
       }()) {
    fs::create_directories(sub, ec);
    if (ec) return fail(at(sub, 0, "cannot create directory: " + ec.message()));
  }

  RecordingWriter writer;
  writer.dir_ = dir;
  writer.meta_.version = kRecordingFormatVersion;
  writer.meta_.exposure_ns = exposure_ns;
  for (std::size_t i = 0; i < camera_names.size(); ++i) {
    auto written = write_calibration(dir / "calib" / (camera_names[i] + ".yaml"), calibrations[i]);
    if (!written) return std::unexpected(written.error());
    RecordingCamera camera;
    camera.name = camera_names[i];
    camera.calibration = calibrations[i];
    writer.meta_.cameras.push_back(std::move(camera));
  }
  return writer;
}

Result<void> RecordingWriter::add_trigger(const TriggerRow& trigger) {
  if (!meta_.triggers.empty() && trigger.seq <= meta_.triggers.back().seq) {
    return fail(at(dir_ / "triggers.csv", 0, seq_problem(trigger.seq, meta_.triggers.back().seq)));
  }
  meta_.triggers.push_back(trigger);
  return {};
}

Result<void> RecordingWriter::add_frame(std::size_t camera_index, FrameRow row, const BayerImage* image) {
  if (camera_index >= meta_.cameras.size()) {
    return fail(at(dir_, 0, "camera index " + std::to_string(camera_index) + " out of range"));
  }
  RecordingCamera& camera = meta_.cameras[camera_index];
  const fs::path frames_file = dir_ / camera.name / "frames.csv";
  const std::string where = "frame seq " + std::to_string(row.seq) + ": ";
  if (!camera.frames.empty() && row.seq <= camera.frames.back().seq) {
    return fail(at(frames_file, 0, seq_problem(row.seq, camera.frames.back().seq)));
  }
  if (row.roi_x < 0 || row.roi_y < 0 || row.roi_x % 2 != 0 || row.roi_y % 2 != 0) {
    return fail(at(frames_file, 0, where + "roi_x and roi_y must be even and >= 0"));
  }
  if (row.width <= 0 || row.height <= 0 ||
      static_cast<std::int64_t>(row.roi_x) + row.width > camera.calibration.image_width ||
      static_cast<std::int64_t>(row.roi_y) + row.height > camera.calibration.image_height) {
    return fail(at(frames_file, 0, where + "ROI is empty or does not fit the calibrated image"));
  }
  if (row.status == FrameStatus::missing) {
    row.file.clear();
  } else {
    if (image == nullptr) return fail(at(frames_file, 0, where + "no image for a frame that is not missing"));
    if (image->width != row.width || image->height != row.height || image->offset_x != row.roi_x ||
        image->offset_y != row.roi_y) {
      return fail(at(frames_file, 0, where + "image size/offset does not match the row"));
    }
    row.file = frame_file_name(row.seq);
    auto written = write_pgm(dir_ / camera.name / row.file, *image);
    if (!written) return std::unexpected(written.error());
  }
  row.line = static_cast<int>(camera.frames.size()) + 2;  // the line it will have in frames.csv
  camera.frames.push_back(std::move(row));
  return {};
}

Result<void> RecordingWriter::add_truth(const TruthRow& truth) {
  const fs::path file = dir_ / "truth.csv";
  if (!meta_.truth.empty() && truth.seq <= meta_.truth.back().seq) {
    return fail(at(file, 0, seq_problem(truth.seq, meta_.truth.back().seq)));
  }
  if (!all_finite(truth.com) || !all_finite(truth.tip) || !all_finite(truth.tail)) {
    return fail(at(file, 0, "non-finite coordinate at seq " + std::to_string(truth.seq)));
  }
  meta_.truth.push_back(truth);
  return {};
}

Result<void> RecordingWriter::add_impact(const ImpactRow& impact) {
  if (!std::isfinite(impact.x) || !std::isfinite(impact.y)) {
    return fail(at(dir_ / "impacts.csv", 0, "non-finite impact point"));
  }
  meta_.impacts.push_back(impact);
  return {};
}

Result<void> RecordingWriter::finish() {
  try {
    std::string triggers = csv_header_line(triggers_header());
    for (const TriggerRow& t : meta_.triggers) triggers += std::to_string(t.seq) + "," + std::to_string(t.t_ns) + "\n";
    auto written = write_file(dir_ / "triggers.csv", triggers);
    if (!written) return written;

    for (const RecordingCamera& camera : meta_.cameras) {
      std::string frames = csv_header_line(frames_header());
      for (const FrameRow& f : camera.frames) {
        frames += std::to_string(f.seq) + "," + std::to_string(f.t_ns) + "," + std::to_string(f.roi_x) + "," +
                  std::to_string(f.roi_y) + "," + std::to_string(f.width) + "," + std::to_string(f.height) + "," +
                  to_string(f.status) + "," + f.file + "\n";
      }
      written = write_file(dir_ / camera.name / "frames.csv", frames);
      if (!written) return written;
    }

    if (!meta_.truth.empty()) {
      std::string truth = csv_header_line(truth_header());
      for (const TruthRow& t : meta_.truth) {
        truth += std::to_string(t.throw_id) + "," + std::to_string(t.seq) + "," + std::to_string(t.t_ns);
        for (const Eigen::Vector3d* p : {&t.com, &t.tip, &t.tail}) {
          for (Eigen::Index axis = 0; axis < 3; ++axis) truth += "," + format_double((*p)(axis));
        }
        truth += "\n";
      }
      written = write_file(dir_ / "truth.csv", truth);
      if (!written) return written;
    }

    if (!meta_.impacts.empty()) {
      std::string impacts = csv_header_line(impacts_header());
      for (const ImpactRow& i : meta_.impacts) {
        impacts += std::to_string(i.throw_id) + "," + std::to_string(i.t_ns) + "," + format_double(i.x) + "," +
                   format_double(i.y) + "\n";
      }
      written = write_file(dir_ / "impacts.csv", impacts);
      if (!written) return written;
    }

    // recording.yaml last: a recording interrupted before this point has no manifest and is
    // refused by the reader instead of being read as complete.
    Manifest manifest;
    manifest.version = meta_.version;
    manifest.exposure_ns = meta_.exposure_ns;
    for (const RecordingCamera& camera : meta_.cameras) manifest.cameras.push_back(camera.name);
    return write_file(dir_ / "recording.yaml", manifest_text(manifest));
  } catch (const std::exception& e) {
    return fail(at(dir_, 0, std::string("unexpected failure writing the recording: ") + e.what()));
  }
}

}  // namespace dartcatch
