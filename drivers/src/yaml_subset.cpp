#include "dartcatch/drivers/yaml_subset.hpp"

#include <utility>

#include "recording/text_io.hpp"

namespace dartcatch {

const YamlNode* YamlNode::find(std::string_view name) const {
  if (kind != Kind::mapping) return nullptr;
  for (const YamlNode& child : children) {
    if (child.key == name) return &child;
  }
  return nullptr;
}

const char* yaml_kind_name(YamlNode::Kind kind) {
  switch (kind) {
    case YamlNode::Kind::scalar: return "a scalar";
    case YamlNode::Kind::sequence: return "a sequence";
    case YamlNode::Kind::mapping: return "a mapping";
  }
  return "?";
}

namespace {

// The recording module's message format and helpers, so all YAML errors read alike.
using recording_detail::at;
using recording_detail::trim;

struct Line {
  int number = 0;
  int indent = 0;
  std::string_view text;  // after the indentation, comment removed, right-trimmed
};

// A '#' starts a comment at the start of the content or after whitespace, outside quotes.
std::string_view strip_comment(std::string_view text) {
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t')) {
      return text.substr(0, i);
    }
  }
  return text;
}

bool is_yaml_directive(std::string_view text) {
  // "%YAML:1.0" is what OpenCV writes, "%YAML 1.0" / "%YAML 1.2" what YAML itself specifies.
  if (text.substr(0, 5) != "%YAML") return false;
  std::string_view rest = text.substr(5);
  if (rest.empty() || (rest[0] != ':' && rest[0] != ' ')) return false;
  rest = trim(rest.substr(1));
  return rest.size() >= 3 && rest[0] == '1' && rest[1] == '.' &&
         rest.substr(2).find_first_not_of("0123456789") == std::string_view::npos;
}

bool is_sequence_item(std::string_view text) { return text == "-" || text.substr(0, 2) == "- "; }

class Parser {
 public:
  Parser(std::vector<Line> lines, const std::filesystem::path& file) : lines_(std::move(lines)), file_(file) {}

  Result<YamlNode> parse_document() {
    if (lines_.empty()) {
      YamlNode empty;
      empty.kind = YamlNode::Kind::mapping;
      empty.line = 1;
      return empty;
    }
    auto root = parse_mapping(lines_[0].indent);
    if (!root) return root;
    if (pos_ < lines_.size()) return fail(at(file_, lines_[pos_].number, "unexpected indentation"));
    return root;
  }

 private:
  std::string error(int line, std::string_view what) const { return at(file_, line, what); }

  Result<YamlNode> parse_mapping(int indent) {
    YamlNode node;
    node.kind = YamlNode::Kind::mapping;
    node.line = lines_[pos_].number;
    while (pos_ < lines_.size()) {
      const Line line = lines_[pos_];
      if (line.indent < indent) break;
      if (line.indent > indent) return fail(error(line.number, "unexpected indentation"));
      if (is_sequence_item(line.text)) return fail(error(line.number, "sequence item where 'key: value' was expected"));
      std::size_t colon = std::string_view::npos;
      for (std::size_t i = 0; i < line.text.size(); ++i) {
        if (line.text[i] == ':' && (i + 1 == line.text.size() || line.text[i + 1] == ' ')) {
          colon = i;
          break;
        }
      }
      if (colon == std::string_view::npos) {
        return fail(error(line.number, "expected 'key: value', got '" + std::string(line.text) + "'"));
      }
      const std::string key(trim(line.text.substr(0, colon)));
      if (key.empty()) return fail(error(line.number, "empty key"));
      if (key.front() == '"' || key.front() == '\'' || key.front() == '?' || key.front() == '[' || key.front() == '{') {
        return fail(error(line.number, "unsupported key syntax '" + key + "'"));
      }
      if (const YamlNode* first = node.find(key)) {
        return fail(error(line.number, "duplicate key '" + key + "' (first at line " + std::to_string(first->line) + ")"));
      }
      ++pos_;
      YamlNode child;
      child.key = key;
      child.line = line.number;
      auto parsed = parse_value(trim(line.text.substr(colon + 1)), line.number, indent, child);
      if (!parsed) return std::unexpected(parsed.error());
      node.children.push_back(std::move(child));
    }
    return node;
  }

  Result<void> parse_value(std::string_view rest, int line, int parent_indent, YamlNode& node) {
    if (!rest.empty() && rest.front() == '!') {
      const auto space = rest.find(' ');
      std::string_view tag = rest.substr(0, space);
      tag.remove_prefix(tag.substr(0, 2) == "!!" ? 2 : 1);
      if (tag.empty()) return fail(error(line, "empty tag"));
      node.tag = std::string(tag);
      rest = space == std::string_view::npos ? std::string_view{} : trim(rest.substr(space));
    }
    if (rest.empty()) {
      if (pos_ < lines_.size()) {
        const Line& next = lines_[pos_];
        const bool item = is_sequence_item(next.text);
        if (next.indent > parent_indent || (item && next.indent == parent_indent)) {
          auto nested = item ? parse_block_sequence(next.indent) : parse_mapping(next.indent);
          if (!nested) return std::unexpected(nested.error());
          node.kind = nested->kind;
          node.children = std::move(nested->children);
          return {};
        }
      }
      node.kind = YamlNode::Kind::scalar;  // "key:" alone is a null value
      return {};
    }
    if (rest.front() == '[') return parse_flow_sequence(rest.substr(1), line, node);
    return parse_scalar(rest, line, node);
  }

  Result<void> parse_scalar(std::string_view text, int line, YamlNode& node) const {
    node.kind = YamlNode::Kind::scalar;
    const char first = text.empty() ? '\0' : text.front();
    if (first == '"' || first == '\'') {
      std::string value;
      std::size_t i = 1;
      bool closed = false;
      for (; i < text.size(); ++i) {
        const char c = text[i];
        if (first == '"' && c == '\\' && i + 1 < text.size()) {
          const char e = text[++i];
          value += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        } else if (first == '\'' && c == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
          value += '\'';
          ++i;
        } else if (c == first) {
          closed = true;
          break;
        } else {
          value += c;
        }
      }
      if (!closed) return fail(error(line, "unterminated quoted string"));
      if (!trim(text.substr(i + 1)).empty()) {
        return fail(error(line, "unexpected text after quoted string: '" + std::string(text.substr(i + 1)) + "'"));
      }
      node.scalar = std::move(value);
      node.quoted = true;
      return {};
    }
    static constexpr std::string_view kUnsupported = "[]{}&*!|>%@`";
    if (first != '\0' && kUnsupported.find(first) != std::string_view::npos) {
      return fail(error(line, "unsupported YAML syntax '" + std::string(text) + "'"));
    }
    node.scalar = std::string(text);
    return {};
  }

  Result<YamlNode> parse_block_sequence(int indent) {
    YamlNode node;
    node.kind = YamlNode::Kind::sequence;
    node.line = lines_[pos_].number;
    while (pos_ < lines_.size() && lines_[pos_].indent == indent && is_sequence_item(lines_[pos_].text)) {
      const Line& line = lines_[pos_];
      const std::string_view item = trim(line.text.substr(1));
      if (item.empty() || is_sequence_item(item) || item.find(": ") != std::string_view::npos || item.back() == ':') {
        return fail(error(line.number, "only scalars are supported as sequence items"));
      }
      YamlNode child;
      child.line = line.number;
      auto parsed = parse_scalar(item, line.number, child);
      if (!parsed) return std::unexpected(parsed.error());
      node.children.push_back(std::move(child));
      ++pos_;
    }
    return node;
  }

  // Items are split at commas outside quotes; the sequence may continue over following lines
  // (OpenCV wraps long data lists) until its ']'.
  Result<void> parse_flow_sequence(std::string_view segment, int line, YamlNode& node) {
    node.kind = YamlNode::Kind::sequence;
    struct RawItem {
      std::string text;
      int line = 0;
    };
    std::vector<RawItem> items;
    RawItem current;
    char quote = 0;
    int segment_line = line;
    bool done = false;
    bool any_comma = false;
    while (!done) {
      for (std::size_t i = 0; i < segment.size(); ++i) {
        const char c = segment[i];
        if (quote != 0) {
          if (c == '\\' && quote == '"' && i + 1 < segment.size()) {
            current.text += c;
            current.text += segment[++i];
            continue;
          }
          if (c == quote) quote = 0;
          current.text += c;
          continue;
        }
        if (c == ',' || c == ']') {
          items.push_back(std::move(current));
          current = RawItem{};
          if (c == ',') {
            any_comma = true;
            continue;
          }
          if (!trim(segment.substr(i + 1)).empty()) {
            return fail(error(segment_line, "unexpected text after ']': '" + std::string(segment.substr(i + 1)) + "'"));
          }
          done = true;
          break;
        }
        if (c == '[' || c == '{') return fail(error(segment_line, "nested collections are not supported"));
        if (c == '"' || c == '\'') quote = c;
        if (current.line == 0 && c != ' ' && c != '\t') current.line = segment_line;
        current.text += c;
      }
      if (done) break;
      if (pos_ >= lines_.size()) return fail(error(line, "unterminated '[' (no closing ']')"));
      current.text += ' ';
      segment = lines_[pos_].text;
      segment_line = lines_[pos_].number;
      ++pos_;
    }
    if (items.size() == 1 && !any_comma && trim(items[0].text).empty()) return {};  // "[]"
    for (const RawItem& raw : items) {
      const std::string_view text = trim(raw.text);
      if (text.empty()) return fail(error(raw.line == 0 ? segment_line : raw.line, "empty item in sequence"));
      YamlNode child;
      child.line = raw.line;
      auto parsed = parse_scalar(text, raw.line, child);
      if (!parsed) return std::unexpected(parsed.error());
      node.children.push_back(std::move(child));
    }
    return {};
  }

  std::vector<Line> lines_;
  const std::filesystem::path& file_;
  std::size_t pos_ = 0;
};

}  // namespace

Result<YamlNode> parse_yaml_subset(std::string_view text, const std::filesystem::path& file) {
  std::vector<Line> lines;
  bool content_seen = false;
  bool document_started = false;
  bool document_ended = false;
  int number = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(start, end - start);
    start = end + 1;
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    std::size_t indent = 0;
    while (indent < raw.size() && (raw[indent] == ' ' || raw[indent] == '\t')) {
      if (raw[indent] == '\t') return fail(at(file, number, "tab in indentation"));
      ++indent;
    }
    std::string_view content = strip_comment(raw.substr(indent));
    while (!content.empty() && (content.back() == ' ' || content.back() == '\t')) content.remove_suffix(1);
    if (content.empty()) continue;
    if (document_ended) return fail(at(file, number, "content after the end of the document ('...')"));
    if (indent == 0 && content.front() == '%') {
      if (content_seen || document_started) return fail(at(file, number, "directive after the start of the document"));
      if (!is_yaml_directive(content)) return fail(at(file, number, "unsupported directive '" + std::string(content) + "'"));
      continue;
    }
    if (indent == 0 && content == "---") {
      if (content_seen || document_started) return fail(at(file, number, "more than one document is not supported"));
      document_started = true;
      continue;
    }
    if (indent == 0 && content == "...") {
      document_ended = true;
      continue;
    }
    content_seen = true;
    lines.push_back(Line{number, static_cast<int>(indent), content});
    if (end == text.size()) break;
  }
  return Parser(std::move(lines), file).parse_document();
}

}  // namespace dartcatch
