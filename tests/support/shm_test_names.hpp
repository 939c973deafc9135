#pragma once
// Unique shared-memory names per test and process, so parallel ctest runs never collide.
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

namespace dartcatch::test {

inline std::string unique_shm_name(const std::string& tag = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "/dartcatch-test-" + std::to_string(getpid()) + "-";
  if (info != nullptr) name += std::string(info->test_suite_name()) + "-" + info->name();
  return name + tag;
}

}  // namespace dartcatch::test
