// Damaged recordings: every kind of damage must give an error naming the file and the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "dartcatch/drivers/recording.hpp"

namespace dartcatch {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

// Replaces line NUMBER (1-based) of FILE.
void set_line(const fs::path& file, int number, const std::string& text) {
  std::istringstream in(read_text(file));
  std::string result;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) result += (n == number ? text : line) + "\n";
  write_text(file, result);
}

CameraCalibration small_calibration() {
  CameraCalibration c;
  c.image_width = 32;
  c.image_height = 24;
  c.camera_matrix << 30.0, 0.0, 16.0, 0.0, 30.0, 12.0, 0.0, 0.0, 1.0;
  return c;
}

FrameRow frame(std::int64_t seq, int x, int y, int w, int h, FrameStatus status) {
  FrameRow row;
  row.seq = seq;
  row.t_ns = 1'000'000'000 + seq * 20'000'000;
  row.roi_x = x;
  row.roi_y = y;
  row.width = w;
  row.height = h;
  row.status = status;
  return row;
}

// cam0/frames.csv of the fixture:        cam1/frames.csv:
//   1 seq,t_ns,...                         1 header
//   2 seq 0, full 32x24, ok                2 seq 0, full, ok
//   3 seq 1, ROI (4,2) 9x5, ok
//   4 seq 2, missing
class DamagedRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("dartcatch_damaged_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    dir_ = root_ / "rec";
    auto writer = RecordingWriter::create(dir_, {"cam0", "cam1"}, {small_calibration(), small_calibration()}, 1000);
    ASSERT_TRUE(writer.has_value()) << writer.error().message;
    for (std::int64_t seq = 0; seq < 3; ++seq) ASSERT_TRUE(writer->add_trigger({seq, seq * 20'000'000}).has_value());
    const BayerImage full(32, 24);
    const BayerImage roi(9, 5, 4, 2);
    ASSERT_TRUE(writer->add_frame(0, frame(0, 0, 0, 32, 24, FrameStatus::ok), &full).has_value());
    ASSERT_TRUE(writer->add_frame(0, frame(1, 4, 2, 9, 5, FrameStatus::ok), &roi).has_value());
    ASSERT_TRUE(writer->add_frame(0, frame(2, 0, 0, 32, 24, FrameStatus::missing), nullptr).has_value());
    ASSERT_TRUE(writer->add_frame(1, frame(0, 0, 0, 32, 24, FrameStatus::ok), &full).has_value());
    TruthRow truth;
    truth.seq = 1;
    ASSERT_TRUE(writer->add_truth(truth).has_value());
    truth.seq = 2;
    ASSERT_TRUE(writer->add_truth(truth).has_value());
    ASSERT_TRUE(writer->add_impact({0, 5, 0.1, 0.2}).has_value());
    ASSERT_TRUE(writer->finish().has_value());
    ASSERT_TRUE(read_recording(dir_).has_value()) << "the undamaged fixture must read";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  // The recording must be refused with a message holding every one of PARTS.
  void expect_read_error(std::initializer_list<std::string> parts) const {
    auto rec = read_recording(dir_);
    ASSERT_FALSE(rec.has_value()) << "damaged recording was accepted";
    for (const std::string& part : parts) {
      EXPECT_NE(rec.error().message.find(part), std::string::npos)
          << "message '" << rec.error().message << "' lacks '" << part << "'";
    }
  }

  // Reads the recording (must succeed) and loads cam0's frame seq 1 (must fail with PARTS).
  void expect_load_error(std::initializer_list<std::string> parts) const {
    auto rec = read_recording(dir_);
    ASSERT_TRUE(rec.has_value()) << rec.error().message;
    auto image = load_frame(dir_, rec->cameras[0], rec->cameras[0].frames[1]);
    ASSERT_FALSE(image.has_value()) << "damaged frame was loaded";
    for (const std::string& part : parts) {
      EXPECT_NE(image.error().message.find(part), std::string::npos)
          << "message '" << image.error().message << "' lacks '" << part << "'";
    }
  }

  fs::path frames0() const { return dir_ / "cam0" / "frames.csv"; }
  fs::path pgm1() const { return dir_ / "cam0" / "00000001.pgm"; }

  // A calibration for cam1 whose rotation (line 15, data on line 19) and presence of
  // translation (lines 20-24) the test chooses; the root mapping starts on line 3.
  void write_cam1_calibration(const std::string& rotation_shape, const std::string& rotation_data,
                              bool with_translation = true, const std::string& fx = "30.") const {
    std::string text =
        "%YAML:1.0\n"
        "---\n"
        "image_width: 32\n"
        "image_height: 24\n"
        "camera_matrix: !!opencv-matrix\n"
        "   rows: 3\n"
        "   cols: 3\n"
        "   dt: d\n"
        "   data: [ " + fx + ", 0., 16., 0., 30., 12., 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n"
        "   rows: 1\n"
        "   cols: 5\n"
        "   dt: d\n"
        "   data: [ 0., 0., 0., 0., 0. ]\n"
        "rotation: !!opencv-matrix\n" +
        rotation_shape +  // two lines: rows, cols
        "   dt: d\n"
        "   data: [ " + rotation_data + " ]\n";
    if (with_translation) {
      text += "translation: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., 0., 1. ]\n";
    }
    write_text(dir_ / "calib" / "cam1.yaml", text);
  }

  fs::path root_;
  fs::path dir_;
};

const std::string k3x3 = "   rows: 3\n   cols: 3\n";
const std::string kIdentity = "1., 0., 0., 0., 1., 0., 0., 0., 1.";

// ---- recording.yaml ----------------------------------------------------------------------

TEST_F(DamagedRecording, MissingManifest) {
  fs::remove(dir_ / "recording.yaml");
  expect_read_error({"recording.yaml", "not found"});
}

TEST_F(DamagedRecording, NewerVersionIsRefused) {
  set_line(dir_ / "recording.yaml", 2, "version: 2");
  expect_read_error({"recording.yaml:2:", "the recording is version 2 and this build reads up to 1"});
}

TEST_F(DamagedRecording, VersionNotAnInteger) {
  set_line(dir_ / "recording.yaml", 2, "version: 1.5");
  expect_read_error({"recording.yaml:2:", "not an integer"});
}

TEST_F(DamagedRecording, WrongFormatMarker) {
  set_line(dir_ / "recording.yaml", 1, "format: something-else");
  expect_read_error({"recording.yaml:1:", "something-else"});
}

TEST_F(DamagedRecording, EmptyCameraList) {
  set_line(dir_ / "recording.yaml", 3, "cameras: []");
  expect_read_error({"recording.yaml:3:", "no cameras"});
}

TEST_F(DamagedRecording, DuplicateCameraName) {
  set_line(dir_ / "recording.yaml", 3, "cameras: [cam0, cam0]");
  expect_read_error({"recording.yaml:3:", "twice"});
}

TEST_F(DamagedRecording, BadCameraName) {
  set_line(dir_ / "recording.yaml", 3, "cameras: [cam0, \"cam/1\"]");
  expect_read_error({"recording.yaml:3:", "bad camera name 'cam/1'"});
}

TEST_F(DamagedRecording, UnterminatedCameraList) {
  set_line(dir_ / "recording.yaml", 3, "cameras: [cam0, cam1");
  expect_read_error({"recording.yaml:3:", "unterminated"});
}

TEST_F(DamagedRecording, TabIndentationInManifest) {
  set_line(dir_ / "recording.yaml", 4, "\texposure_ns: 1000");
  expect_read_error({"recording.yaml:4:", "tab"});
}

TEST_F(DamagedRecording, DuplicateManifestKey) {
  set_line(dir_ / "recording.yaml", 4, "version: 1");
  expect_read_error({"recording.yaml:4:", "duplicate key 'version' (first at line 2)"});
}

// ---- calibration -------------------------------------------------------------------------

TEST_F(DamagedRecording, MissingCalibrationFile) {
  fs::remove(dir_ / "calib" / "cam1.yaml");
  expect_read_error({"calib/cam1.yaml", "not found"});
}

TEST_F(DamagedRecording, HandWrittenCalibrationFixtureIsValid) {
  write_cam1_calibration(k3x3, kIdentity);  // guards the line numbers the tests below rely on
  auto rec = read_recording(dir_);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  EXPECT_EQ(rec->cameras[1].calibration.translation.z(), 1.0);
}

TEST_F(DamagedRecording, NonOrthonormalRotation) {
  write_cam1_calibration(k3x3, "1., 0.1, 0., 0., 1., 0., 0., 0., 1.");
  expect_read_error({"calib/cam1.yaml:15:", "not orthonormal"});
}

TEST_F(DamagedRecording, MirroringRotation) {
  write_cam1_calibration(k3x3, "1., 0., 0., 0., 1., 0., 0., 0., -1.");
  expect_read_error({"calib/cam1.yaml:15:", "determinant"});
}

TEST_F(DamagedRecording, RotationOfWrongShape) {
  write_cam1_calibration("   rows: 1\n   cols: 9\n", kIdentity);
  expect_read_error({"calib/cam1.yaml:15:", "rotation: expected a 3x3 matrix, got 1x9"});
}

TEST_F(DamagedRecording, MatrixDataCountDoesNotMatchShape) {
  write_cam1_calibration(k3x3, "1., 0., 0., 0., 1., 0., 0., 0.");
  expect_read_error({"calib/cam1.yaml:19:", "data has 8 values"});
}

TEST_F(DamagedRecording, BadNumberInMatrixData) {
  write_cam1_calibration(k3x3, "1., 0., 0., 0., 1x, 0., 0., 0., 1.");
  expect_read_error({"calib/cam1.yaml:19:", "bad number '1x'"});
}

TEST_F(DamagedRecording, MissingCalibrationKey) {
  write_cam1_calibration(k3x3, kIdentity, /*with_translation=*/false);
  expect_read_error({"calib/cam1.yaml:3:", "missing key 'translation'"});
}

TEST_F(DamagedRecording, NonPositiveFocalLength) {
  write_cam1_calibration(k3x3, kIdentity, true, "-30.");
  expect_read_error({"calib/cam1.yaml:5:", "fx and fy must be positive"});
}

// ---- triggers.csv ------------------------------------------------------------------------

TEST_F(DamagedRecording, MissingTriggers) {
  fs::remove(dir_ / "triggers.csv");
  expect_read_error({"triggers.csv", "not found"});
}

TEST_F(DamagedRecording, BadTriggersHeader) {
  set_line(dir_ / "triggers.csv", 1, "seq,time");
  expect_read_error({"triggers.csv:1:", "bad header 'seq,time'"});
}

TEST_F(DamagedRecording, NonIncreasingTriggerSeq) {
  set_line(dir_ / "triggers.csv", 4, "1,50000000");
  expect_read_error({"triggers.csv:4:", "column seq", "does not increase"});
}

TEST_F(DamagedRecording, EmptyLineInsideTriggers) {
  set_line(dir_ / "triggers.csv", 3, "");
  expect_read_error({"triggers.csv:3:", "empty line"});
}

// ---- frames.csv --------------------------------------------------------------------------

TEST_F(DamagedRecording, BadFramesHeader) {
  set_line(frames0(), 1, "seq,t_ns,roi_x,roi_y,width,height,state,file");
  expect_read_error({"cam0/frames.csv:1:", "bad header"});
}

TEST_F(DamagedRecording, WrongColumnCount) {
  set_line(frames0(), 3, "1,1020000000,4,2,9,5,ok");
  expect_read_error({"cam0/frames.csv:3:", "expected 8 columns, got 7"});
}

TEST_F(DamagedRecording, BadNumber) {
  set_line(frames0(), 3, "1,x1,4,2,9,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3: column t_ns: bad number 'x1'"});
}

TEST_F(DamagedRecording, NumberWithTrailingJunk) {
  set_line(frames0(), 3, "1,1020000000,4,2,9a,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "column width: bad number '9a'"});
}

TEST_F(DamagedRecording, NonIncreasingFrameSeq) {
  set_line(frames0(), 3, "0,1020000000,4,2,9,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "seq 0 does not increase (previous 0)"});
}

TEST_F(DamagedRecording, OddRoiX) {
  set_line(frames0(), 3, "1,1020000000,3,2,9,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "column roi_x", "even"});
}

TEST_F(DamagedRecording, NegativeRoiY) {
  set_line(frames0(), 3, "1,1020000000,4,-2,9,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "column roi_y"});
}

TEST_F(DamagedRecording, RoiOutsideCalibratedImage) {
  set_line(frames0(), 3, "1,1020000000,24,2,9,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "does not fit the calibrated image 32x24"});
}

TEST_F(DamagedRecording, ZeroWidth) {
  set_line(frames0(), 3, "1,1020000000,4,2,0,5,ok,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "column width: must be > 0"});
}

TEST_F(DamagedRecording, BadStatus) {
  set_line(frames0(), 3, "1,1020000000,4,2,9,5,good,00000001.pgm");
  expect_read_error({"cam0/frames.csv:3:", "column status: bad status 'good'"});
}

TEST_F(DamagedRecording, MissingFrameNamesAFile) {
  set_line(frames0(), 4, "2,1040000000,0,0,32,24,missing,00000002.pgm");
  expect_read_error({"cam0/frames.csv:4:", "column file", "missing frame has no file"});
}

TEST_F(DamagedRecording, OkFrameWithoutFile) {
  set_line(frames0(), 3, "1,1020000000,4,2,9,5,ok,");
  expect_read_error({"cam0/frames.csv:3:", "must name a file"});
}

TEST_F(DamagedRecording, FileOutsideCameraDirectory) {
  set_line(frames0(), 3, "1,1020000000,4,2,9,5,ok,../cam1/00000000.pgm");
  expect_read_error({"cam0/frames.csv:3:", "must be a path inside cam0/"});
}

TEST_F(DamagedRecording, MissingPgmFile) {
  fs::remove(pgm1());
  expect_read_error({"cam0/frames.csv:3:", "00000001.pgm", "not found"});
}

TEST_F(DamagedRecording, MissingFramesCsv) {
  fs::remove(dir_ / "cam1" / "frames.csv");
  expect_read_error({"cam1/frames.csv", "not found"});
}

// ---- truth.csv / impacts.csv -------------------------------------------------------------

TEST_F(DamagedRecording, BadNumberInTruth) {
  set_line(dir_ / "truth.csv", 3, "0,2,0,0,0,0,0,0,1.5.2,0,0,0");
  expect_read_error({"truth.csv:3:", "column tip_z: bad number '1.5.2'"});
}

TEST_F(DamagedRecording, NonFiniteTruth) {
  set_line(dir_ / "truth.csv", 2, "0,1,0,nan,0,0,0,0,0,0,0,0");
  expect_read_error({"truth.csv:2:", "column com_x: bad number 'nan'"});
}

TEST_F(DamagedRecording, NonIncreasingTruthSeq) {
  set_line(dir_ / "truth.csv", 3, "0,1,0,0,0,0,0,0,0,0,0,0");
  expect_read_error({"truth.csv:3:", "does not increase"});
}

TEST_F(DamagedRecording, BadImpactsHeader) {
  set_line(dir_ / "impacts.csv", 1, "throw,t_ns,x");
  expect_read_error({"impacts.csv:1:", "bad header"});
}

TEST_F(DamagedRecording, WrongColumnCountInImpacts) {
  set_line(dir_ / "impacts.csv", 2, "0,5,0.1,0.2,0.3");
  expect_read_error({"impacts.csv:2:", "expected 4 columns, got 5"});
}

// ---- PGM files (found when the frame is loaded) ------------------------------------------

TEST_F(DamagedRecording, PgmSizeDoesNotMatchRow) {
  ASSERT_TRUE(write_pgm(pgm1(), BayerImage(8, 5)).has_value());
  expect_load_error({"cam0/frames.csv:3:", "00000001.pgm", "PGM is 8x5 but the row says 9x5"});
}

TEST_F(DamagedRecording, PgmBadMagic) {
  std::string bytes = read_text(pgm1());
  bytes[1] = '6';
  write_text(pgm1(), bytes);
  expect_load_error({"cam0/frames.csv:3:", "00000001.pgm", "magic 'P6'"});
}

TEST_F(DamagedRecording, PgmTruncatedData) {
  std::string bytes = read_text(pgm1());
  bytes.resize(bytes.size() - 3);
  write_text(pgm1(), bytes);
  expect_load_error({"cam0/frames.csv:3:", "00000001.pgm", "truncated pixel data: 42 bytes, expected 45"});
}

TEST_F(DamagedRecording, PgmTrailingData) {
  write_text(pgm1(), read_text(pgm1()) + "xx");
  expect_load_error({"cam0/frames.csv:3:", "00000001.pgm", "2 bytes of trailing data"});
}

TEST_F(DamagedRecording, PgmWrongMaxval) {
  write_text(pgm1(), "P5\n9 5\n65535\n" + std::string(90, '\0'));
  expect_load_error({"cam0/frames.csv:3:", "00000001.pgm", "maxval 65535"});
}

TEST_F(DamagedRecording, PgmDeletedAfterReading) {
  auto rec = read_recording(dir_);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  fs::remove(pgm1());
  auto image = load_frame(dir_, rec->cameras[0], rec->cameras[0].frames[1]);
  ASSERT_FALSE(image.has_value());
  EXPECT_NE(image.error().message.find("cam0/frames.csv:3:"), std::string::npos) << image.error().message;
  EXPECT_NE(image.error().message.find("00000001.pgm: file not found"), std::string::npos) << image.error().message;
}

TEST_F(DamagedRecording, LoadingAMissingFrameIsAnError) {
  auto rec = read_recording(dir_);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  auto image = load_frame(dir_, rec->cameras[0], rec->cameras[0].frames[2]);
  ASSERT_FALSE(image.has_value());
  EXPECT_NE(image.error().message.find("cam0/frames.csv:4:"), std::string::npos) << image.error().message;
  EXPECT_NE(image.error().message.find("status missing"), std::string::npos) << image.error().message;
}

TEST_F(DamagedRecording, ReadPgmNamesTheFile) {
  write_text(pgm1(), "P2\n9 5\n255\n");
  auto image = read_pgm(pgm1());
  ASSERT_FALSE(image.has_value());
  EXPECT_NE(image.error().message.find("00000001.pgm"), std::string::npos) << image.error().message;
  write_text(pgm1(), "P5\n9 x\n255\n");
  image = read_pgm(pgm1());
  ASSERT_FALSE(image.has_value());
  EXPECT_NE(image.error().message.find("bad height"), std::string::npos) << image.error().message;
  write_text(pgm1(), "");
  image = read_pgm(pgm1());
  ASSERT_FALSE(image.has_value());
  EXPECT_NE(image.error().message.find("not a binary PGM"), std::string::npos) << image.error().message;
}

}  // namespace
}  // namespace dartcatch
