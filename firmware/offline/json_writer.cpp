#include "firmware/offline/json_writer.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string_view>

namespace teleloco::cli {
namespace {

// The length of the well-formed UTF-8 sequence that s starts with, or 0 if it starts with none
// (Unicode table 3-7: no overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t utf8SequenceLength(std::string_view s) {
  const auto byte = [s](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char lead = byte(0);
  if (lead < 0x80) return 1;
  std::size_t length = 0;
  unsigned char low = 0x80;  // the range of the second byte depends on the first
  unsigned char high = 0xBF;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) low = 0xA0;
    if (lead == 0xED) high = 0x9F;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) low = 0x90;
    if (lead == 0xF4) high = 0x8F;
  } else {
    return 0;
  }
  if (s.size() < length || byte(1) < low || byte(1) > high) return 0;
  for (std::size_t i = 2; i < length; ++i) {
    if ((byte(i) & 0xC0) != 0x80) return 0;
  }
  return length;
}

}  // namespace

void JsonObjectWriter::begin() {
  text_.clear();
  text_ += '{';
  first_member_ = true;
}

void JsonObjectWriter::number(std::string_view key, double value) {
  writeKey(key);
  writeNumber(value);
}

void JsonObjectWriter::string(std::string_view key, std::string_view value) {
  writeKey(key);
  writeString(value);
}

void JsonObjectWriter::array(std::string_view key, std::span<const double> values) {
  writeKey(key);
  writeArray(values);
}

void JsonObjectWriter::rows(std::string_view key, std::span<const double> row_major,
                            std::size_t columns) {
  writeKey(key);
  text_ += '[';
  for (std::size_t start = 0; columns != 0 && start < row_major.size(); start += columns) {
    if (start != 0) text_ += ',';
    writeArray(row_major.subspan(start, std::min(columns, row_major.size() - start)));
  }
  text_ += ']';
}

const std::string& JsonObjectWriter::end() {
  text_ += '}';
  return text_;
}

void JsonObjectWriter::writeKey(std::string_view key) {
  if (!first_member_) text_ += ',';
  first_member_ = false;
  text_ += '"';
  text_ += key;
  text_ += "\":";
}

void JsonObjectWriter::writeNumber(double value) {
  if (!std::isfinite(value)) {
    text_ += "null";
    return;
  }
  // Shortest round-trip form (like "%.17g", but without the noise digits), locale-independent.
  std::array<char, 32> buffer;
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  text_.append(buffer.data(), result.ptr);
}

void JsonObjectWriter::writeArray(std::span<const double> values) {
  text_ += '[';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i != 0) text_ += ',';
    writeNumber(values[i]);
  }
  text_ += ']';
}

void JsonObjectWriter::writeString(std::string_view value) {
  constexpr std::string_view kHex = "0123456789abcdef";
  constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD in UTF-8
  text_ += '"';
  while (!value.empty()) {
    const char c = value.front();
    const auto code = static_cast<unsigned char>(c);
    std::size_t length = 1;
    if (c == '"' || c == '\\') {
      text_ += '\\';
      text_ += c;
    } else if (c == '\n') {
      text_ += "\\n";
    } else if (c == '\t') {
      text_ += "\\t";
    } else if (c == '\r') {
      text_ += "\\r";
    } else if (code < 0x20) {
      text_ += "\\u00";
      text_ += kHex[code >> 4];
      text_ += kHex[code & 0xF];
    } else {
      length = utf8SequenceLength(value);
      if (length == 0) {
        text_ += kReplacement;
        length = 1;
      } else {
        text_ += value.substr(0, length);
      }
    }
    value.remove_prefix(length);
  }
  text_ += '"';
}

}  // namespace teleloco::cli
