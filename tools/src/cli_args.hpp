#pragma once
// A small, strict command-line parser: unknown options, missing values and bad numbers are
// errors that name the option; --help prints the generated usage.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/tools/commands.hpp"

namespace dartcatch::tools {

class ArgParser {
 public:
  ArgParser(std::string command, std::string summary);

  void positional(std::string name, std::string* target, std::string help);
  void option(std::string name, std::string* target, std::string help);
  void option(std::string name, int* target, std::string help);
  void option(std::string name, double* target, std::string help);
  void option(std::string name, std::uint64_t* target, std::string help);
  void flag(std::string name, bool* target, std::string help);

  // true: parsed, go on; false: --help was printed; error: usage problem (message says what).
  Result<bool> parse(Args args) const;
  std::string usage() const;

 private:
  struct Option {
    std::string name;
    std::string value_name;  // empty for flags
    std::string help;
    std::string default_text;
    std::function<Result<void>(std::string_view)> set;
  };
  struct Positional {
    std::string name;
    std::string help;
    std::string* target;
  };
  void add(std::string name, std::string value_name, std::string help, std::string default_text,
           std::function<Result<void>(std::string_view)> set);

  std::string command_;
  std::string summary_;
  std::vector<Option> options_;
  std::vector<Positional> positionals_;
};

// Runs a parse and turns its outcome into an exit code: -1 means "go on".
int parse_or_exit_code(const ArgParser& parser, Args args);

}  // namespace dartcatch::tools
