#pragma once
/// @file json_reader.h
/// Just enough of a JSON reader to check the teleloco program's output: objects, arrays,
/// numbers and null; keys without escapes. Test-only.

#include <string>
#include <string_view>
#include <vector>

namespace teleloco::test {

struct JsonValue {
  enum class Kind { kNull, kNumber, kArray, kObject };
  Kind kind = Kind::kNull;
  double number = 0.0;
  std::vector<JsonValue> items;   ///< array elements, or object member values
  std::vector<std::string> keys;  ///< object member names, parallel to items

  /// The member named key; throws std::runtime_error if this is not an object or has no such key.
  const JsonValue& at(std::string_view key) const;
  /// The elements of an array of numbers; throws if it is anything else.
  std::vector<double> numbers() const;
};

/// Parses text as exactly one JSON value (surrounding whitespace allowed); throws
/// std::runtime_error naming the offset of the first thing it cannot read.
JsonValue parseJson(std::string_view text);

}  // namespace teleloco::test
