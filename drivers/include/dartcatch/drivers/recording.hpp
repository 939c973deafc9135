#pragma once
// The recording format, version 1 (docs/recording-format.md is the contract). Reading checks
// every file and line; damaged input gives an Error naming the file and line, never a crash.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/error.hpp"

namespace dartcatch {

inline constexpr int kRecordingFormatVersion = 1;

enum class FrameStatus : std::uint8_t { ok, incomplete, missing };
const char* to_string(FrameStatus status);

struct TriggerRow {
  std::int64_t seq = 0;
  std::int64_t t_ns = 0;  // hardware trigger time
};

struct FrameRow {
  std::int64_t seq = 0;
  std::int64_t t_ns = 0;  // exposure start
  int roi_x = 0;
  int roi_y = 0;
  int width = 0;
  int height = 0;
  FrameStatus status = FrameStatus::ok;
  std::string file;  // relative to DIR/<cam>/; empty when missing
  int line = 0;      // line in frames.csv (set by the reader; for messages)
};

struct TruthRow {
  int throw_id = 0;
  std::int64_t seq = 0;
  std::int64_t t_ns = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d tail = Eigen::Vector3d::Zero();
};

struct ImpactRow {
  int throw_id = 0;
  std::int64_t t_ns = 0;
  double x = 0.0;
  double y = 0.0;
};

struct RecordingCamera {
  std::string name;
  CameraCalibration calibration;
  std::vector<FrameRow> frames;  // in file order (seq ascending)
};

struct Recording {
  int version = kRecordingFormatVersion;
  std::int64_t exposure_ns = 0;  // optional key in recording.yaml; 0 when absent
  std::vector<RecordingCamera> cameras;
  std::vector<TriggerRow> triggers;
  std::vector<TruthRow> truth;     // empty when truth.csv is absent
  std::vector<ImpactRow> impacts;  // empty when impacts.csv is absent
};

// Reads the metadata of DIR (yaml, calibrations, csv files). Frame pixels are loaded on demand.
Result<Recording> read_recording(const std::filesystem::path& dir);
// Loads one frame's PGM and checks it against its row (size, status).
Result<BayerImage> load_frame(const std::filesystem::path& dir, const RecordingCamera& camera,
                              const FrameRow& row);

// OpenCV FileStorage YAML calibration file (DIR/calib/<cam>.yaml).
Result<CameraCalibration> read_calibration(const std::filesystem::path& file);
Result<void> write_calibration(const std::filesystem::path& file, const CameraCalibration& cal);

// Binary PGM (P5, maxval 255).
Result<BayerImage> read_pgm(const std::filesystem::path& file);
Result<void> write_pgm(const std::filesystem::path& file, const BayerImage& image);

// Streaming writer: frames are written as they come, metadata files on finish().
class RecordingWriter {
 public:
  static Result<RecordingWriter> create(const std::filesystem::path& dir,
                                        const std::vector<std::string>& camera_names,
                                        const std::vector<CameraCalibration>& calibrations,
                                        std::int64_t exposure_ns);
  Result<void> add_trigger(const TriggerRow& trigger);
  // Writes the PGM (unless status is missing) and records the row; row.file is filled in.
  Result<void> add_frame(std::size_t camera_index, FrameRow row, const BayerImage* image);
  Result<void> add_truth(const TruthRow& truth);
  Result<void> add_impact(const ImpactRow& impact);
  Result<void> finish();

 private:
  std::filesystem::path dir_;
  Recording meta_;
};

}  // namespace dartcatch
