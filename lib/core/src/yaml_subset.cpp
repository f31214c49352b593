#include "yaml_subset.hpp"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <vector>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh::detail {
namespace {

/// Camera files nest three deep (header.stamp.secs); this bounds the recursion on hostile input.
constexpr int kMaxDepth = 32;

struct Line {
  std::size_t number = 0;  ///< 1-based, for messages
  std::size_t indent = 0;  ///< leading spaces
  std::string_view text;   ///< without indentation, comment and trailing blanks
};

/// The first position in `s` outside single or double quotes where `at(s, i)` holds, or npos.
template <typename Predicate>
std::size_t find_unquoted(std::string_view s, Predicate at) {
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (at(s, i)) {
      return i;
    }
  }
  return std::string_view::npos;
}

/// A comment starts at '#' at the line's start or after a blank, outside quotes.
std::string_view strip_comment(std::string_view s) {
  return s.substr(0, find_unquoted(s, [](std::string_view t, std::size_t i) {
                    return t[i] == '#' && (i == 0 || t[i - 1] == ' ' || t[i - 1] == '\t');
                  }));
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& name) : name_(name) {
    std::size_t number = 0;
    while (!text.empty()) {
      const std::size_t end = text.find('\n');
      std::string_view raw = text.substr(0, end);
      text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
      ++number;
      const std::size_t first = raw.find_first_not_of(" \t");
      if (first != std::string_view::npos &&
          raw.substr(0, first).find('\t') != std::string_view::npos) {
        fail(number, "a tab in the indentation");
      }
      const std::string_view body = trim(strip_comment(raw));
      if (body.empty() || body == "---" || body == "...") continue;
      lines_.push_back({number, raw.find_first_not_of(' '), body});
    }
  }

  nlohmann::json document() {
    if (lines_.empty()) fail(1, "empty document");
    nlohmann::json value = block(lines_.front().indent, 0);
    if (next_ < lines_.size()) fail(lines_[next_].number, "indentation does not match");
    return value;
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    throw Error(name_ + ": line " + std::to_string(line) + ": " + what +
                " (fruitmesh reads the part of YAML that camera files use)");
  }

  /// A mapping or a sequence whose entries start at column `indent`.
  nlohmann::json block(std::size_t indent, int depth) {
    if (depth > kMaxDepth) fail(lines_[next_].number, "nested too deep");
    const bool sequence = is_item(lines_[next_].text);
    nlohmann::json out = sequence ? nlohmann::json::array() : nlohmann::json::object();
    while (next_ < lines_.size() && lines_[next_].indent == indent &&
           is_item(lines_[next_].text) == sequence) {
      const Line line = lines_[next_++];
      if (sequence) {
        const std::string_view rest = trim(line.text.substr(1));
        if (rest.empty()) {
          out.push_back(nested(line, indent, depth));
        } else if (rest.find(": ") != std::string_view::npos || rest.back() == ':') {
          fail(line.number, "a mapping inside a sequence item");
        } else {
          out.push_back(scalar_or_flow(rest, line.number));
        }
        continue;
      }
      const std::size_t colon = key_end(line.text);
      if (colon == std::string_view::npos) fail(line.number, "expected 'key: value'");
      const std::string key = unquote(trim(line.text.substr(0, colon)), line.number);
      if (out.contains(key)) fail(line.number, "key '" + key + "' given twice");
      const std::string_view rest = trim(line.text.substr(colon + 1));
      out[key] = rest.empty() ? nested(line, indent, depth) : scalar_or_flow(rest, line.number);
    }
    return out;
  }

  /// The value of a key or item with nothing after it: a deeper block, a sequence at the key's
  /// own indentation (as `ros2 topic echo` writes lists), or null.
  nlohmann::json nested(const Line& owner, std::size_t indent, int depth) {
    if (next_ >= lines_.size()) return nullptr;
    const Line& following = lines_[next_];
    if (following.indent > indent) return block(following.indent, depth + 1);
    if (following.indent == indent && is_item(following.text) && !is_item(owner.text)) {
      return block(indent, depth + 1);
    }
    return nullptr;
  }

  static bool is_item(std::string_view text) {
    return text == "-" || (text.size() >= 2 && text[0] == '-' && text[1] == ' ');
  }

  /// Where a mapping key ends: the first ':' followed by a blank or the line's end, outside
  /// quotes.
  static std::size_t key_end(std::string_view text) {
    return find_unquoted(text, [](std::string_view t, std::size_t i) {
      return t[i] == ':' && (i + 1 == t.size() || t[i + 1] == ' ');
    });
  }

  std::string unquote(std::string_view s, std::size_t line) const {
    if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
      const std::string_view inner = s.substr(1, s.size() - 2);
      if (s.front() == '"' && inner.find('\\') != std::string_view::npos) {
        fail(line, "escapes in a quoted string");
      }
      return std::string(inner);
    }
    if (!s.empty() && (s.front() == '"' || s.front() == '\'')) fail(line, "unterminated quote");
    return std::string(s);
  }

  nlohmann::json scalar_or_flow(std::string_view s, std::size_t line) const {
    if (s.front() == '[') {
      if (s.back() != ']') fail(line, "a flow sequence that does not close on its line");
      nlohmann::json out = nlohmann::json::array();
      std::string_view inner = trim(s.substr(1, s.size() - 2));
      while (!inner.empty()) {
        const std::size_t comma = inner.find(',');
        const std::string_view item = trim(inner.substr(0, comma));
        if (item.empty()) fail(line, "an empty item in a flow sequence");
        if (item.front() == '[' || item.front() == '{') fail(line, "a nested flow collection");
        out.push_back(scalar(item, line));
        if (comma == std::string_view::npos) break;
        inner = trim(inner.substr(comma + 1));
        if (inner.empty()) fail(line, "a trailing comma in a flow sequence");
      }
      return out;
    }
    if (s.front() == '{') fail(line, "a flow mapping");
    return scalar(s, line);
  }

  nlohmann::json scalar(std::string_view s, std::size_t line) const {
    const char first = s.front();
    if (first == '&' || first == '*' || first == '!' || first == '|' || first == '>') {
      fail(line, "anchors, aliases, tags and block scalars");
    }
    if (first == '"' || first == '\'') return unquote(s, line);
    if (s == "null" || s == "~") return nullptr;
    if (s == "true") return true;
    if (s == "false") return false;
    std::string_view digits = s;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    long long integer = 0;
    auto [iend, iec] = std::from_chars(digits.data(), digits.data() + digits.size(), integer);
    if (iec == std::errc() && iend == digits.data() + digits.size()) return integer;
    double value = 0;
    auto [dend, dec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (dec == std::errc() && dend == digits.data() + digits.size()) return value;
    return std::string(s);  // plain text (.nan and .inf too: every number a reader needs is
                            // checked finite, so these are refused there by name)
  }

  const std::string& name_;
  std::vector<Line> lines_;
  std::size_t next_ = 0;
};

}  // namespace

nlohmann::json parse_yaml_subset(std::string_view text, const std::string& name) {
  if (text.find('\0') != std::string_view::npos) throw Error(name + ": binary data in a text file");
  return Parser(text, name).document();
}

}  // namespace fruitmesh::detail
