#pragma once
// A small reader of DBC files (messages and little-endian signals, which is all
// deploy/dartcatch.dbc uses): lets tests decode frames the way CAN tools do, from the file
// itself rather than from the encoder's constants.
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace dbc {

struct Signal {
  std::string name;
  int start = 0, length = 0;
  bool little_endian = true, is_signed = false;
  double factor = 1.0, offset = 0.0, minimum = 0.0, maximum = 0.0;
  std::string unit;
};

struct Message {
  std::uint32_t id = 0;
  std::string name;
  int dlc = 0;
  std::vector<Signal> signals;
  const Signal* signal(const std::string& n) const {
    for (const Signal& s : signals) {
      if (s.name == n) return &s;
    }
    return nullptr;
  }
};

struct Database {
  std::map<std::uint32_t, Message> messages;
  std::string error;  // empty when the file was read
  const Message* by_name(const std::string& n) const {
    for (const auto& [id, m] : messages) {
      if (m.name == n) return &m;
    }
    return nullptr;
  }
};

inline Database read(const std::string& path) {
  Database db;
  std::ifstream in(path);
  if (!in) {
    db.error = path + ": cannot open";
    return db;
  }
  const std::regex bo(R"(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)");
  const std::regex sg(
      R"(^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([-+0-9.eE]+),([-+0-9.eE]+)\)\s*\[([-+0-9.eE]+)\|([-+0-9.eE]+)\]\s*\"([^\"]*)\".*$)");
  std::string line;
  Message* current = nullptr;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::smatch m;
    if (std::regex_match(line, m, bo)) {
      Message msg;
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.name = m[2];
      msg.dlc = std::stoi(m[3]);
      current = &db.messages[msg.id];
      *current = msg;
    } else if (std::regex_match(line, m, sg)) {
      if (current == nullptr) {
        db.error = path + ":" + std::to_string(number) + ": signal outside a message";
        return db;
      }
      Signal s;
      s.name = m[1];
      s.start = std::stoi(m[2]);
      s.length = std::stoi(m[3]);
      s.little_endian = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.minimum = std::stod(m[8]);
      s.maximum = std::stod(m[9]);
      s.unit = m[10];
      current->signals.push_back(s);
    } else if (line.rfind(" SG_", 0) == 0) {
      db.error = path + ":" + std::to_string(number) + ": unreadable signal: " + line;
      return db;
    } else if (line.empty()) {
      current = nullptr;
    }
  }
  return db;
}

// The physical value of `s` in an 8-byte-or-longer payload (little-endian signals only).
inline std::optional<double> decode(const Signal& s, const std::uint8_t* data, int len) {
  if (!s.little_endian || s.start + s.length > 8 * len || s.length > 64) return std::nullopt;
  std::uint64_t raw = 0;
  for (int i = 0; i < s.length; ++i) {
    const int bit = s.start + i;
    if ((data[bit / 8] >> (bit % 8)) & 1U) raw |= std::uint64_t{1} << i;
  }
  double value = 0.0;
  if (s.is_signed && s.length < 64 && (raw >> (s.length - 1)) & 1U) {
    value = static_cast<double>(static_cast<std::int64_t>(raw) - (std::int64_t{1} << s.length));
  } else {
    value = static_cast<double>(raw);
  }
  return value * s.factor + s.offset;
}

// A candump log line's frame ("(1.000) vcan0 120#0011223344556677", or "  vcan0  120   [8]  00 11 ...").
struct LoggedFrame {
  std::uint32_t id = 0;
  std::vector<std::uint8_t> data;
};

inline std::optional<LoggedFrame> parse_candump_line(const std::string& line) {
  LoggedFrame f;
  std::smatch m;
  static const std::regex log(R"(([0-9A-Fa-f]{3,8})#([0-9A-Fa-f]*)\s*$)");
  static const std::regex plain(R"(^\s*\S+\s+([0-9A-Fa-f]{3,8})\s+\[(\d+)\]\s+((?:[0-9A-Fa-f]{2}\s*)*)$)");
  std::string bytes;
  if (std::regex_search(line, m, log)) {
    f.id = static_cast<std::uint32_t>(std::stoul(m[1], nullptr, 16));
    bytes = m[2];
  } else if (std::regex_match(line, m, plain)) {
    f.id = static_cast<std::uint32_t>(std::stoul(m[1], nullptr, 16));
    for (char c : std::string(m[3])) {
      if (c != ' ') bytes += c;
    }
  } else {
    return std::nullopt;
  }
  if (bytes.size() % 2 != 0) return std::nullopt;
  for (std::size_t i = 0; i < bytes.size(); i += 2) {
    f.data.push_back(static_cast<std::uint8_t>(std::stoul(bytes.substr(i, 2), nullptr, 16)));
  }
  return f;
}

}  // namespace dbc
