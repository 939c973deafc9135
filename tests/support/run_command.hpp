#pragma once
// Runs a shell command as a user would and returns what it printed (stdout and stderr), with
// its exit status in *status (as pclose gives it).
#include <cstdio>
#include <string>

namespace dartcatch::test {

inline std::string run_command(const std::string& command, int* status) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return "popen failed";
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  *status = pclose(pipe);
  return output;
}

}  // namespace dartcatch::test
