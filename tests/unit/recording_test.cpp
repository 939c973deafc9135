// Round trips through RecordingWriter / read_recording, and reading files made by other tools.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "dartcatch/drivers/recording.hpp"

namespace dartcatch {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("dartcatch_recording_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

CameraCalibration calibration(int width, int height, double angle, double shift) {
  CameraCalibration c;
  c.image_width = width;
  c.image_height = height;
  c.camera_matrix << 700.1234567890123, 0.25, 330.5, 0.0, 705.987654321, 240.125, 0.0, 0.0, 1.0;
  c.distortion = {-0.21, 0.12, 0.0011, -0.0007, 1.0 / 3.0};
  c.rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  c.translation = Eigen::Vector3d(0.1 + shift, -0.05, 0.4 / 3.0);
  return c;
}

BayerImage pattern(int width, int height, int ox, int oy, int salt) {
  BayerImage image(width, height, ox, oy);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) image.at(x, y) = static_cast<std::uint8_t>((x * 7 + y * 13 + salt) % 256);
  }
  return image;
}

void expect_same_calibration(const CameraCalibration& a, const CameraCalibration& b) {
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.image_height, b.image_height);
  EXPECT_TRUE(a.camera_matrix == b.camera_matrix) << a.camera_matrix << "\nvs\n" << b.camera_matrix;
  EXPECT_EQ(a.distortion, b.distortion);
  EXPECT_TRUE(a.rotation == b.rotation) << a.rotation << "\nvs\n" << b.rotation;
  EXPECT_TRUE(a.translation == b.translation) << a.translation.transpose() << " vs " << b.translation.transpose();
}

struct Expected {
  std::vector<std::vector<FrameRow>> frames;
  std::vector<std::vector<BayerImage>> images;  // empty image for missing frames
};

FrameRow frame(std::int64_t seq, int x, int y, int w, int h, FrameStatus status) {
  FrameRow row;
  row.seq = seq;
  row.t_ns = 1'000'000'000 + seq * 20'000'000 + 1234;
  row.roi_x = x;
  row.roi_y = y;
  row.width = w;
  row.height = h;
  row.status = status;
  return row;
}

TEST(Recording, FullRoundTripKeepsEveryField) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "rec";
  const std::vector<CameraCalibration> cals{calibration(96, 64, 0.3, 0.0), calibration(80, 60, -0.7, 1.0)};
  auto writer = RecordingWriter::create(dir, {"cam0", "cam1"}, cals, 1'000'000);
  ASSERT_TRUE(writer.has_value()) << writer.error().message;

  for (std::int64_t seq = 0; seq < 4; ++seq) {
    ASSERT_TRUE(writer->add_trigger({seq, 1'000'000'000 + seq * 20'000'000}).has_value());
  }
  Expected expected;
  expected.frames.resize(2);
  expected.images.resize(2);
  const std::vector<std::vector<FrameRow>> rows{
      {frame(0, 0, 0, 96, 64, FrameStatus::ok), frame(1, 10, 6, 33, 21, FrameStatus::ok),
       frame(2, 0, 0, 96, 64, FrameStatus::incomplete), frame(3, 0, 0, 96, 64, FrameStatus::missing)},
      {frame(0, 0, 0, 80, 60, FrameStatus::ok), frame(1, 0, 0, 80, 60, FrameStatus::missing),
       frame(3, 2, 4, 15, 9, FrameStatus::ok)}};
  for (std::size_t cam = 0; cam < 2; ++cam) {
    for (const FrameRow& row : rows[cam]) {
      BayerImage image;
      if (row.status != FrameStatus::missing) {
        image = pattern(row.width, row.height, row.roi_x, row.roi_y, static_cast<int>(row.seq + 50 * cam));
      }
      auto added = writer->add_frame(cam, row, row.status == FrameStatus::missing ? nullptr : &image);
      ASSERT_TRUE(added.has_value()) << added.error().message;
      expected.images[cam].push_back(image);
    }
  }
  TruthRow truth;
  truth.throw_id = 2;
  truth.seq = 1;
  truth.t_ns = 1'020'000'000;
  truth.com = Eigen::Vector3d(0.1, 1.0 / 3.0, -2.5e-300);
  truth.tip = Eigen::Vector3d(123456.789e10, -0.0, std::nextafter(1.0, 2.0));
  truth.tail = Eigen::Vector3d(-1.0 / 7.0, 2.0 / 3.0, 1e-17);
  ASSERT_TRUE(writer->add_truth(truth).has_value());
  TruthRow truth2 = truth;
  truth2.seq = 2;
  truth2.com.x() = 0.7;
  ASSERT_TRUE(writer->add_truth(truth2).has_value());
  ASSERT_TRUE(writer->add_impact({2, 1'060'000'000, 0.012345678901234567, -1.0 / 3.0}).has_value());
  auto finished = writer->finish();
  ASSERT_TRUE(finished.has_value()) << finished.error().message;

  auto rec = read_recording(dir);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  EXPECT_EQ(rec->version, 1);
  EXPECT_EQ(rec->exposure_ns, 1'000'000);
  ASSERT_EQ(rec->triggers.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rec->triggers[i].seq, static_cast<std::int64_t>(i));
    EXPECT_EQ(rec->triggers[i].t_ns, 1'000'000'000 + static_cast<std::int64_t>(i) * 20'000'000);
  }
  ASSERT_EQ(rec->cameras.size(), 2u);
  EXPECT_EQ(rec->cameras[0].name, "cam0");
  EXPECT_EQ(rec->cameras[1].name, "cam1");
  for (std::size_t cam = 0; cam < 2; ++cam) {
    const RecordingCamera& camera = rec->cameras[cam];
    expect_same_calibration(camera.calibration, cals[cam]);
    ASSERT_EQ(camera.frames.size(), rows[cam].size());
    for (std::size_t i = 0; i < rows[cam].size(); ++i) {
      const FrameRow& got = camera.frames[i];
      const FrameRow& want = rows[cam][i];
      SCOPED_TRACE("camera " + camera.name + " frame " + std::to_string(i));
      EXPECT_EQ(got.seq, want.seq);
      EXPECT_EQ(got.t_ns, want.t_ns);
      EXPECT_EQ(got.roi_x, want.roi_x);
      EXPECT_EQ(got.roi_y, want.roi_y);
      EXPECT_EQ(got.width, want.width);
      EXPECT_EQ(got.height, want.height);
      EXPECT_EQ(got.status, want.status);
      EXPECT_EQ(got.line, static_cast<int>(i) + 2);
      if (want.status == FrameStatus::missing) {
        EXPECT_TRUE(got.file.empty());
        auto image = load_frame(dir, camera, got);
        ASSERT_FALSE(image.has_value());
        EXPECT_NE(image.error().message.find("missing"), std::string::npos) << image.error().message;
        continue;
      }
      char name[32];
      std::snprintf(name, sizeof name, "%08lld.pgm", static_cast<long long>(want.seq));
      EXPECT_EQ(got.file, name);
      auto image = load_frame(dir, camera, got);
      ASSERT_TRUE(image.has_value()) << image.error().message;
      const BayerImage& want_image = expected.images[cam][i];
      EXPECT_EQ(image->width, want_image.width);
      EXPECT_EQ(image->height, want_image.height);
      EXPECT_EQ(image->offset_x, want.roi_x);
      EXPECT_EQ(image->offset_y, want.roi_y);
      EXPECT_EQ(image->pixels, want_image.pixels);
    }
  }
  ASSERT_EQ(rec->truth.size(), 2u);
  EXPECT_EQ(rec->truth[0].throw_id, 2);
  EXPECT_EQ(rec->truth[0].seq, 1);
  EXPECT_EQ(rec->truth[0].t_ns, 1'020'000'000);
  EXPECT_TRUE(rec->truth[0].com == truth.com);
  EXPECT_TRUE(rec->truth[0].tip == truth.tip);
  EXPECT_TRUE(std::signbit(rec->truth[0].tip.y())) << "-0.0 keeps its sign";
  EXPECT_TRUE(rec->truth[0].tail == truth.tail);
  EXPECT_TRUE(rec->truth[1].com == truth2.com);
  ASSERT_EQ(rec->impacts.size(), 1u);
  EXPECT_EQ(rec->impacts[0].throw_id, 2);
  EXPECT_EQ(rec->impacts[0].t_ns, 1'060'000'000);
  EXPECT_EQ(rec->impacts[0].x, 0.012345678901234567);
  EXPECT_EQ(rec->impacts[0].y, -1.0 / 3.0);
}

TEST(Recording, OptionalFilesAbsentGiveEmptyVectors) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "rec";
  auto writer = RecordingWriter::create(dir, {"left"}, {calibration(32, 32, 0.1, 0.0)}, 0);
  ASSERT_TRUE(writer.has_value()) << writer.error().message;
  ASSERT_TRUE(writer->add_trigger({5, 77}).has_value());
  ASSERT_TRUE(writer->finish().has_value());
  EXPECT_FALSE(fs::exists(dir / "truth.csv"));
  EXPECT_FALSE(fs::exists(dir / "impacts.csv"));
  auto rec = read_recording(dir);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  EXPECT_EQ(rec->exposure_ns, 0);
  EXPECT_TRUE(rec->truth.empty());
  EXPECT_TRUE(rec->impacts.empty());
  ASSERT_EQ(rec->cameras.size(), 1u);
  EXPECT_TRUE(rec->cameras[0].frames.empty());
  ASSERT_EQ(rec->triggers.size(), 1u);
  EXPECT_EQ(rec->triggers[0].t_ns, 77);
}

TEST(Recording, CalibrationWriteReadIsExact) {
  TempDir tmp;
  const CameraCalibration cal = calibration(656, 490, 1.234567, 0.5);
  ASSERT_TRUE(write_calibration(tmp.path() / "c.yaml", cal).has_value());
  auto back = read_calibration(tmp.path() / "c.yaml");
  ASSERT_TRUE(back.has_value()) << back.error().message;
  expect_same_calibration(*back, cal);
}

TEST(Recording, ReadsHandWrittenOpenCvCalibration) {
  TempDir tmp;
  const fs::path file = tmp.path() / "cam0.yaml";
  write_text(file,
             "%YAML:1.0\n"
             "---\n"
             "calibration_time: \"Mon 3 Mar 2025 # not a comment\"\n"
             "image_width: 656\n"
             "image_height: 490\n"
             "# intrinsics from the checkerboard run\n"
             "camera_matrix: !!opencv-matrix\n"
             "   rows: 3\n"
             "   cols: 3\n"
             "   dt: f\n"
             "   data: [ 7.0000000000000000e+02, 0., 3.2800000000000000e+02, 0.,\n"
             "       7.0500000000000000e+02, 2.4500000000000000e+02, 0., 0., 1. ]\n"
             "\n"
             "distortion_coefficients: !!opencv-matrix\n"
             "   rows: 5\n"
             "   cols: 1\n"
             "   dt: d\n"
             "   data: [ -2.1e-01, 1.2e-01,\n"
             "      1.1e-03, -7.0e-04, 0. ]   # k1 k2 p1 p2 k3\n"
             "rotation: !!opencv-matrix\n"
             "   rows: 3\n"
             "   cols: 3\n"
             "   dt: d\n"
             "   data: [ 0., -1., 0.,\n"
             "           1., 0., 0.,\n"
             "           0., 0., 1. ]\n"
             "translation: !!opencv-matrix\n"
             "   rows: 3\n"
             "   cols: 1\n"
             "   dt: d\n"
             "   data: [ 1.5e-01, -2.0e-02, 1.25 ]\n"
             "avg_reprojection_error: 2.3e-01\n");
  auto cal = read_calibration(file);
  ASSERT_TRUE(cal.has_value()) << cal.error().message;
  EXPECT_EQ(cal->image_width, 656);
  EXPECT_EQ(cal->image_height, 490);
  EXPECT_EQ(cal->camera_matrix(0, 0), 700.0);
  EXPECT_EQ(cal->camera_matrix(0, 2), 328.0);
  EXPECT_EQ(cal->camera_matrix(1, 1), 705.0);
  EXPECT_EQ(cal->camera_matrix(1, 2), 245.0);
  EXPECT_EQ(cal->camera_matrix(2, 2), 1.0);
  EXPECT_EQ(cal->distortion[0], -0.21);
  EXPECT_EQ(cal->distortion[3], -7.0e-04);
  EXPECT_EQ(cal->distortion[4], 0.0);
  EXPECT_EQ(cal->rotation(0, 1), -1.0);  // data is row-major
  EXPECT_EQ(cal->rotation(1, 0), 1.0);
  EXPECT_EQ(cal->translation, Eigen::Vector3d(0.15, -0.02, 1.25));
}

TEST(Recording, ReadsCalibrationWithYamlDirectiveSpaceOrNoDirective) {
  TempDir tmp;
  const std::string body =
      "image_width: 64\nimage_height: 48\n"
      "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [50, 0, 32, 0, 50, 24, 0, 0, 1]\n"
      "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [0, 0, 0, 0, 0]\n"
      "rotation: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      "translation: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [0, 0, 2]\n";
  for (const std::string prefix : {"%YAML 1.0\n---\n", "", "---\n"}) {
    write_text(tmp.path() / "c.yaml", prefix + body);
    auto cal = read_calibration(tmp.path() / "c.yaml");
    ASSERT_TRUE(cal.has_value()) << "prefix '" << prefix << "': " << cal.error().message;
    EXPECT_EQ(cal->translation.z(), 2.0);
    EXPECT_EQ(cal->camera_matrix(1, 2), 24.0);
  }
}

TEST(Recording, ManifestAllowsCommentsBlankLinesAndUnknownKeys) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "rec";
  auto writer = RecordingWriter::create(dir, {"a-1", "B_2"}, {calibration(16, 16, 0.1, 0.0), calibration(16, 16, 0.2, 0.0)}, 5);
  ASSERT_TRUE(writer.has_value()) << writer.error().message;
  ASSERT_TRUE(writer->finish().has_value());
  write_text(dir / "recording.yaml",
             "# made by another tool\n"
             "\n"
             "format: dartcatch-recording   # marker\n"
             "operator: \"Ann\"\n"
             "version: 1\n"
             "cameras: [ a-1,\n"
             "           B_2 ]\n"
             "exposure_ns: 250000\n"
             "future_section:\n"
             "  nested: 3\n");
  auto rec = read_recording(dir);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  EXPECT_EQ(rec->exposure_ns, 250000);
  ASSERT_EQ(rec->cameras.size(), 2u);
  EXPECT_EQ(rec->cameras[0].name, "a-1");
  EXPECT_EQ(rec->cameras[1].name, "B_2");
}

TEST(Recording, PgmRoundTripWithOddSize) {
  TempDir tmp;
  const BayerImage image = pattern(7, 3, 0, 0, 9);
  ASSERT_TRUE(write_pgm(tmp.path() / "x.pgm", image).has_value());
  auto back = read_pgm(tmp.path() / "x.pgm");
  ASSERT_TRUE(back.has_value()) << back.error().message;
  EXPECT_EQ(back->width, 7);
  EXPECT_EQ(back->height, 3);
  EXPECT_EQ(back->pixels, image.pixels);
}

TEST(Recording, PgmHeaderWithCommentIsRead) {
  TempDir tmp;
  write_text(tmp.path() / "c.pgm", std::string("P5\n# from a camera tool\n2 2\n255\n") + "\x01\x02\x03\xff");
  auto image = read_pgm(tmp.path() / "c.pgm");
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_EQ(image->at(1, 1), 255);
  EXPECT_EQ(image->at(0, 1), 3);
}

TEST(Recording, ToStringNamesEveryStatus) {
  EXPECT_STREQ(to_string(FrameStatus::ok), "ok");
  EXPECT_STREQ(to_string(FrameStatus::incomplete), "incomplete");
  EXPECT_STREQ(to_string(FrameStatus::missing), "missing");
}

TEST(RecordingWriter, RefusesWhatTheReaderWouldReject) {
  TempDir tmp;
  EXPECT_FALSE(RecordingWriter::create(tmp.path() / "a", {"cam0", "cam0"},
                                       {calibration(16, 16, 0.1, 0.0), calibration(16, 16, 0.1, 0.0)}, 0)
                   .has_value());
  EXPECT_FALSE(RecordingWriter::create(tmp.path() / "b", {"cam 0"}, {calibration(16, 16, 0.1, 0.0)}, 0).has_value());
  CameraCalibration skewed = calibration(16, 16, 0.1, 0.0);
  skewed.rotation(0, 0) += 0.01;
  EXPECT_FALSE(RecordingWriter::create(tmp.path() / "c", {"cam0"}, {skewed}, 0).has_value());

  auto writer = RecordingWriter::create(tmp.path() / "d", {"cam0"}, {calibration(16, 16, 0.1, 0.0)}, 0);
  ASSERT_TRUE(writer.has_value()) << writer.error().message;
  const BayerImage image = pattern(4, 4, 1, 0, 0);
  FrameRow odd = frame(0, 1, 0, 4, 4, FrameStatus::ok);
  EXPECT_FALSE(writer->add_frame(0, odd, &image).has_value());
  const BayerImage big = pattern(16, 16, 2, 0, 0);
  EXPECT_FALSE(writer->add_frame(0, frame(0, 2, 0, 16, 16, FrameStatus::ok), &big).has_value()) << "outside";
  EXPECT_FALSE(writer->add_frame(0, frame(0, 0, 0, 4, 4, FrameStatus::ok), nullptr).has_value());
  EXPECT_FALSE(writer->add_frame(1, frame(0, 0, 0, 4, 4, FrameStatus::missing), nullptr).has_value());
  ASSERT_TRUE(writer->add_frame(0, frame(3, 0, 0, 4, 4, FrameStatus::missing), nullptr).has_value());
  EXPECT_FALSE(writer->add_frame(0, frame(3, 0, 0, 4, 4, FrameStatus::missing), nullptr).has_value()) << "seq";
  ASSERT_TRUE(writer->add_trigger({1, 0}).has_value());
  EXPECT_FALSE(writer->add_trigger({1, 0}).has_value());

  // A non-empty directory is never reused.
  fs::create_directories(tmp.path() / "e");
  write_text(tmp.path() / "e" / "x", "old");
  auto reused = RecordingWriter::create(tmp.path() / "e", {"cam0"}, {calibration(16, 16, 0.1, 0.0)}, 0);
  ASSERT_FALSE(reused.has_value());
  EXPECT_NE(reused.error().message.find("not empty"), std::string::npos) << reused.error().message;
}

}  // namespace
}  // namespace dartcatch
