#pragma once
/// @file json_writer.h
/// A minimal writer of flat JSON objects of numbers, number arrays and strings, one object per
/// line, for machine-readable tool output. Numbers are written in the shortest form that reads
/// back to the same double; non-finite values, which JSON cannot express, are written as null.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace teleloco::cli {

class JsonObjectWriter {
 public:
  /// Starts a new object, discarding the previous one (the buffer is reused).
  void begin();
  /// Keys are program constants and are written as they are: they must need no escaping.
  void number(std::string_view key, double value);
  /// A string value, escaped. Messages may quote user input, so bytes that are not valid UTF-8
  /// are written as U+FFFD: the output stays valid JSON whatever the value holds.
  void string(std::string_view key, std::string_view value);
  void array(std::string_view key, std::span<const double> values);
  /// An array of rows, each an array of `columns` (> 0) numbers, from values stored row by row.
  void rows(std::string_view key, std::span<const double> row_major, std::size_t columns);
  /// Closes the object and returns its text (without a newline); valid until the next begin().
  const std::string& end();

 private:
  void writeKey(std::string_view key);
  void writeNumber(double value);
  void writeArray(std::span<const double> values);
  void writeString(std::string_view value);

  std::string text_;
  bool first_member_ = true;
};

}  // namespace teleloco::cli
