#include "cli_args.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>

namespace dartcatch::tools {

namespace {
template <class T>
Result<T> parse_number(std::string_view option, std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    return fail("option --" + std::string(option) + ": '" + std::string(text) + "' is not a valid number");
  }
  return value;
}

template <class T>
std::string show(T value) {
  std::ostringstream s;
  s << value;
  return s.str();
}
}  // namespace

ArgParser::ArgParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void ArgParser::add(std::string name, std::string value_name, std::string help, std::string default_text,
                    std::function<Result<void>(std::string_view)> set) {
  options_.push_back({std::move(name), std::move(value_name), std::move(help), std::move(default_text), std::move(set)});
}

void ArgParser::positional(std::string name, std::string* target, std::string help) {
  positionals_.push_back({std::move(name), std::move(help), target});
}

void ArgParser::option(std::string name, std::string* target, std::string help) {
  add(name, "TEXT", std::move(help), *target, [target](std::string_view v) -> Result<void> {
    *target = std::string(v);
    return {};
  });
}

void ArgParser::option(std::string name, int* target, std::string help) {
  add(name, "N", std::move(help), show(*target), [target, name](std::string_view v) -> Result<void> {
    auto r = parse_number<int>(name, v);
    if (!r) return std::unexpected(r.error());
    *target = *r;
    return {};
  });
}

void ArgParser::option(std::string name, double* target, std::string help) {
  add(name, "X", std::move(help), show(*target), [target, name](std::string_view v) -> Result<void> {
    auto r = parse_number<double>(name, v);
    if (!r) return std::unexpected(r.error());
    *target = *r;
    return {};
  });
}

void ArgParser::option(std::string name, std::uint64_t* target, std::string help) {
  add(name, "N", std::move(help), show(*target), [target, name](std::string_view v) -> Result<void> {
    auto r = parse_number<std::uint64_t>(name, v);
    if (!r) return std::unexpected(r.error());
    *target = *r;
    return {};
  });
}

void ArgParser::flag(std::string name, bool* target, std::string help) {
  add(std::move(name), "", std::move(help), "", [target](std::string_view) -> Result<void> {
    *target = true;
    return {};
  });
}

Result<bool> ArgParser::parse(Args args) const {
  std::size_t next_positional = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view arg = args[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(usage().c_str(), stdout);
      return false;
    }
    if (arg.starts_with("--")) {
      std::string_view name = arg.substr(2);
      std::string_view inline_value;
      bool has_inline = false;
      if (const auto eq = name.find('='); eq != std::string_view::npos) {
        inline_value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_inline = true;
      }
      const Option* found = nullptr;
      for (const Option& o : options_) {
        if (o.name == name) found = &o;
      }
      if (found == nullptr) return fail("unknown option --" + std::string(name) + " (see " + command_ + " --help)");
      if (found->value_name.empty()) {
        if (has_inline) return fail("option --" + std::string(name) + " takes no value");
        if (auto r = found->set({}); !r) return std::unexpected(r.error());
        continue;
      }
      std::string_view value;
      if (has_inline) {
        value = inline_value;
      } else {
        if (i + 1 >= args.size()) return fail("option --" + std::string(name) + " needs a value");
        value = args[++i];
      }
      if (auto r = found->set(value); !r) return std::unexpected(r.error());
      continue;
    }
    if (next_positional >= positionals_.size()) {
      return fail("unexpected argument '" + std::string(arg) + "' (see " + command_ + " --help)");
    }
    *positionals_[next_positional++].target = std::string(arg);
  }
  if (next_positional < positionals_.size()) {
    return fail("missing argument " + positionals_[next_positional].name + " (see " + command_ + " --help)");
  }
  return true;
}

std::string ArgParser::usage() const {
  std::ostringstream out;
  out << "usage: " << command_;
  for (const Positional& p : positionals_) out << ' ' << p.name;
  if (!options_.empty()) out << " [options]";
  out << "\n\n" << summary_ << "\n";
  if (!positionals_.empty()) {
    out << "\narguments:\n";
    for (const Positional& p : positionals_) out << "  " << p.name << "\n      " << p.help << "\n";
  }
  if (!options_.empty()) {
    out << "\noptions:\n";
    for (const Option& o : options_) {
      out << "  --" << o.name;
      if (!o.value_name.empty()) out << ' ' << o.value_name;
      out << "\n      " << o.help;
      if (!o.value_name.empty() && !o.default_text.empty()) out << " (default: " << o.default_text << ")";
      out << "\n";
    }
  }
  out << "  --help\n      show this help\n";
  return out.str();
}

int parse_or_exit_code(const ArgParser& parser, Args args) {
  const auto parsed = parser.parse(args);
  if (!parsed) {
    std::fprintf(stderr, "dartcatch: %s\n", parsed.error().message.c_str());
    return 2;
  }
  return *parsed ? -1 : 0;
}

}  // namespace dartcatch::tools
