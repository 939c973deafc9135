#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include <fstream>

#include "dartcatch/tools/predictions.hpp"

namespace dartcatch::tools {
namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("dartcatch_pred_" + std::to_string(::getpid()) + "_" + name);
}

TEST(PredictionsCsv, RoundTrip) {
  const auto file = temp_file("rt.csv");
  const std::vector<PredictionRow> rows = {{1'000'000'123, 4, 0.0123456789, -0.1, 1e-5, -2e-7, 3e-5, 1'300'000'000, 7}};
  ASSERT_TRUE(write_predictions(file, rows));
  const auto back = read_predictions(file);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->size(), 1u);
  EXPECT_EQ((*back)[0].t_ns, rows[0].t_ns);
  EXPECT_EQ((*back)[0].track, 4);
  EXPECT_NEAR((*back)[0].x, rows[0].x, 1e-9);
  EXPECT_NEAR((*back)[0].cov_xy, rows[0].cov_xy, 1e-15);
  EXPECT_EQ((*back)[0].n_meas, 7);
  std::filesystem::remove(file);
}

TEST(PredictionsCsv, DamagedRowsNameFileLineAndColumn) {
  const auto file = temp_file("bad.csv");
  std::ofstream(file) << kPredictionsHeader << "\n1,2,0.1,0.2,1e-6,0,1e-6,5,3\n1,2,zz,0.2,1e-6,0,1e-6,5,3\n";
  auto r = read_predictions(file);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(file.string() + ":3:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("column x"), std::string::npos) << r.error().message;

  std::ofstream(file) << kPredictionsHeader << "\n1,2,0.1\n";
  r = read_predictions(file);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(":2: expected 9 columns, found 3"), std::string::npos) << r.error().message;

  std::ofstream(file) << "t,track\n";
  r = read_predictions(file);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(":1: expected header"), std::string::npos) << r.error().message;
  std::filesystem::remove(file);
  EXPECT_FALSE(read_predictions(file));
}

}  // namespace
}  // namespace dartcatch::tools
