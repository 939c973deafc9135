#pragma once
// A small strict JSON parser for tests that check files the tools write (summaries, the latency
// profiler's JSON, Chrome trace-event files): objects, arrays, strings (with escapes), numbers,
// true/false/null. Throws std::runtime_error with the byte offset on malformed input.
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace dartcatch::test {

struct JsonValue {
  using Object = std::map<std::string, JsonValue>;
  using Array = std::vector<JsonValue>;
  std::variant<std::nullptr_t, bool, double, std::string, std::shared_ptr<Array>, std::shared_ptr<Object>> v;

  bool is_object() const { return std::holds_alternative<std::shared_ptr<Object>>(v); }
  bool is_array() const { return std::holds_alternative<std::shared_ptr<Array>>(v); }
  bool is_number() const { return std::holds_alternative<double>(v); }
  bool is_string() const { return std::holds_alternative<std::string>(v); }
  const Object& object() const { return *std::get<std::shared_ptr<Object>>(v); }
  const Array& array() const { return *std::get<std::shared_ptr<Array>>(v); }
  double number() const { return std::get<double>(v); }
  const std::string& string() const { return std::get<std::string>(v); }
  bool has(const std::string& key) const { return is_object() && object().count(key) > 0; }
  const JsonValue& operator[](const std::string& key) const {
    const auto it = object().find(key);
    if (it == object().end()) throw std::runtime_error("no key '" + key + "'");
    return it->second;
  }
};

class JsonParser {
 public:
  static JsonValue parse(const std::string& text) {
    JsonParser p(text);
    JsonValue v = p.value();
    p.space();
    if (p.pos_ != text.size()) p.error("trailing characters");
    return v;
  }

 private:
  explicit JsonParser(const std::string& text) : s_(text) {}
  [[noreturn]] void error(const std::string& what) const {
    throw std::runtime_error("JSON at byte " + std::to_string(pos_) + ": " + what);
  }
  void space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\t' || s_[pos_] == '\r')) ++pos_;
  }
  char peek() {
    space();
    if (pos_ >= s_.size()) error("unexpected end");
    return s_[pos_];
  }
  void expect(char c) {
    if (peek() != c) error(std::string("expected '") + c + "'");
    ++pos_;
  }
  JsonValue value() {
    const char c = peek();
    if (c == '{') return object();
    if (c == '[') return array();
    if (c == '"') return JsonValue{string()};
    if (s_.compare(pos_, 4, "true") == 0) return pos_ += 4, JsonValue{true};
    if (s_.compare(pos_, 5, "false") == 0) return pos_ += 5, JsonValue{false};
    if (s_.compare(pos_, 4, "null") == 0) return pos_ += 4, JsonValue{nullptr};
    return JsonValue{number()};
  }
  JsonValue object() {
    expect('{');
    auto o = std::make_shared<JsonValue::Object>();
    if (peek() == '}') return ++pos_, JsonValue{o};
    for (;;) {
      if (peek() != '"') error("expected a key");
      std::string key = string();
      expect(':');
      if (!o->emplace(key, value()).second) error("duplicate key '" + key + "'");
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      expect('}');
      return JsonValue{o};
    }
  }
  JsonValue array() {
    expect('[');
    auto a = std::make_shared<JsonValue::Array>();
    if (peek() == ']') return ++pos_, JsonValue{a};
    for (;;) {
      a->push_back(value());
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      expect(']');
      return JsonValue{a};
    }
  }
  std::string string() {
    expect('"');
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != '"') {
      char c = s_[pos_++];
      if (static_cast<unsigned char>(c) < 0x20) error("control character in a string");
      if (c == '\\') {
        if (pos_ >= s_.size()) error("unfinished escape");
        const char e = s_[pos_++];
        switch (e) {
          case '"': case '\\': case '/': out += e; break;
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          case 'r': out += '\r'; break;
          case 'b': out += '\b'; break;
          case 'f': out += '\f'; break;
          case 'u':
            if (pos_ + 4 > s_.size()) error("short \\u escape");
            out += static_cast<char>(std::strtol(s_.substr(pos_, 4).c_str(), nullptr, 16));
            pos_ += 4;
            break;
          default: error("bad escape");
        }
        continue;
      }
      out += c;
    }
    if (pos_ >= s_.size()) error("unterminated string");
    ++pos_;
    return out;
  }
  double number() {
    const char* begin = s_.c_str() + pos_;
    char* end = nullptr;
    const double d = std::strtod(begin, &end);
    if (end == begin) error("expected a value");
    pos_ += static_cast<std::size_t>(end - begin);
    return d;
  }
  const std::string& s_;
  std::size_t pos_ = 0;
};

}  // namespace dartcatch::test
