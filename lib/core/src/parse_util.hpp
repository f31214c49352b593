#pragma once
// Bounds-checked cursors over a file held in memory, shared by every reader. Each read that
// would run past the end throws Error naming the file, so no reader can overrun its input.

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh::detail {

inline bool is_finite(const Vec3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

template <typename T>
T byteswap_value(T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

/// The T stored at `bytes`, which need not be aligned, byte-swapped when `swap`, as a double:
/// the binary readers' one way to decode a scalar from a record.
template <typename T>
double load_binary(const char* bytes, bool swap) {
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return static_cast<double>(swap ? byteswap_value(value) : value);
}

/// Reads fixed-size binary values in either byte order.
class ByteCursor {
 public:
  ByteCursor(std::string_view data, const std::string& name, bool big_endian)
      : data_(data), name_(name), swap_(big_endian != (std::endian::native == std::endian::big)) {}

  template <typename T>
  T read(const char* what) {
    require(sizeof(T), what);
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return swap_ ? byteswap_value(value) : value;
  }

  void skip(std::size_t bytes, const char* what) {
    require(bytes, what);
    pos_ += bytes;
  }

  /// The next `bytes` bytes as one view, for readers that decode fixed-size records in bulk.
  std::string_view take(std::size_t bytes, const char* what) {
    require(bytes, what);
    const std::string_view out = data_.substr(pos_, bytes);
    pos_ += bytes;
    return out;
  }

  bool swaps() const { return swap_; }

  void require(std::size_t bytes, const char* what) const {
    if (bytes > remaining()) throw Error(name_ + ": truncated " + what);
  }

  std::size_t remaining() const { return data_.size() - pos_; }
  std::size_t position() const { return pos_; }

 private:
  std::string_view data_;
  const std::string& name_;
  bool swap_;
  std::size_t pos_ = 0;
};

/// Reads whitespace-separated tokens and whole lines from text, tracking the line number for
/// error messages.
class TextCursor {
 public:
  TextCursor(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  bool at_end() const { return pos_ >= text_.size(); }
  std::size_t line() const { return line_; }
  std::size_t remaining() const { return text_.size() - pos_; }
  std::string_view rest() const { return text_.substr(pos_); }

  /// The next line without its terminator (\n, \r\n or \r); empty at the end.
  std::string_view next_line() {
    error_line_ = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    std::string_view line = text_.substr(start, pos_ - start);
    if (pos_ < text_.size()) {
      if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
      ++pos_;
      ++line_;
    }
    return line;
  }

  /// The next token, skipping any whitespace including line breaks; empty at the end.
  std::string_view next_token() {
    skip_space();
    error_line_ = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  double next_double(const char* what) { return parse_double(require_token(what), what); }

  template <typename Int>
  Int next_int(const char* what) {
    return parse_int<Int>(require_token(what), what);
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name_ + ": line " + std::to_string(error_line_) + ": " + what);
  }

  double parse_double(std::string_view token, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec == std::errc::result_out_of_range) {
      // Overflowing text such as 1e999 reads as the infinity it denotes, so that the
      // non-finite filter counts it like any other infinite coordinate.
      return token.front() == '-' ? -HUGE_VAL : HUGE_VAL;
    }
    if (ec != std::errc() || end != token.data() + token.size()) {
      fail(std::string("expected a number for ") + what + ", found '" + printable(token) + "'");
    }
    return value;
  }

  template <typename Int>
  Int parse_int(std::string_view token, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    Int value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size()) {
      fail(std::string("expected an integer for ") + what + ", found '" + printable(token) + "'");
    }
    return value;
  }

  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }

  /// A token shortened and stripped of control bytes, fit for a one-line error message.
  static std::string printable(std::string_view token) {
    std::string out;
    for (char c : token.substr(0, 32)) {
      out +=
          (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?' : c;
    }
    if (token.size() > 32) out += "...";
    return out;
  }

 private:
  std::string_view require_token(const char* what) {
    std::string_view token = next_token();
    if (token.empty()) throw Error(name_ + ": unexpected end of file reading " + what);
    return token;
  }

  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n' ||
          (text_[pos_] == '\r' && (pos_ + 1 >= text_.size() || text_[pos_ + 1] != '\n'))) {
        ++line_;
      }
      ++pos_;
    }
  }

  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  /// The line errors name: that of the last line or token read (line_ is already past a line
  /// next_line returned).
  std::size_t error_line_ = 1;
};

/// Splits a line into whitespace-separated words (at most `max_words`; the rest is ignored).
template <std::size_t N>
std::size_t split_words(std::string_view line, std::string_view (&words)[N]) {
  std::size_t count = 0, pos = 0;
  while (count < N) {
    while (pos < line.size() && TextCursor::is_space(line[pos])) ++pos;
    if (pos >= line.size()) break;
    const std::size_t start = pos;
    while (pos < line.size() && !TextCursor::is_space(line[pos])) ++pos;
    words[count++] = line.substr(start, pos - start);
  }
  return count;
}

/// Throws if text that should be human-readable holds NUL bytes: binary garbage handed to a
/// text reader gets a clear message instead of a confusing parse error deep inside.
inline void require_text(std::string_view bytes, const std::string& name, const char* format) {
  if (bytes.find('\0') != std::string_view::npos) {
    throw Error(name + ": binary data in a " + format + " text file");
  }
}

/// The float nearest `value`, as a double. Kept out of line on purpose: GCC 12 at -O3 folds a
/// vectorised pair of double -> float -> double conversions into nothing (seen on Debian 12's
/// g++ 12.2), and a call it cannot inline is a conversion it cannot fold.
[[gnu::noinline]] inline double round_to_float(double value) {
  return static_cast<double>(static_cast<float>(value));
}

/// Appends a number in the shortest form that reads back to the same double.
inline void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? end : buffer);
}

template <typename T>
void append_binary(std::string& out, T value, bool big_endian) {
  if (big_endian != (std::endian::native == std::endian::big)) value = byteswap_value(value);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace fruitmesh::detail
