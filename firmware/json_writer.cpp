#include "firmware/json_writer.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

namespace teleloco::cli {

void JsonObjectWriter::begin() {
  text_.clear();
  text_ += '{';
  first_member_ = true;
}

void JsonObjectWriter::number(std::string_view key, double value) {
  writeKey(key);
  writeNumber(value);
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

}  // namespace teleloco::cli
