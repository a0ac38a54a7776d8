#include "firmware/offline/number_list.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace teleloco::cli {
namespace {

std::string quoted(std::string_view field) {
  // Appended piece by piece: "'" + std::string(field) trips GCC 12's false -Wrestrict warning.
  std::string text;
  text.reserve(field.size() + 2);
  text += '\'';
  text += field;
  text += '\'';
  return text;
}

// std::from_chars rather than strtod, which follows LC_NUMERIC (under de_DE it stops at the "."
// of "0.5"). from_chars rejects a leading '+', which people do type, so that is skipped here.
std::optional<std::string> parseNumber(std::string_view field, double& value) {
  std::string_view digits = field;
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-' && digits[1] != '+') {
    digits.remove_prefix(1);
  }
  const char* const end = digits.data() + digits.size();
  const auto [stop, error] = std::from_chars(digits.data(), end, value);
  if (error == std::errc::result_out_of_range) return quoted(field) + " is out of range";
  if (error != std::errc() || stop != end) return quoted(field) + " is not a number";
  return std::nullopt;
}

}  // namespace

bool isListSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

std::optional<std::string> parseNumbers(std::string_view text, std::size_t count,
                                        std::vector<double>& values) {
  values.clear();
  std::size_t i = 0;
  const auto skipSpace = [&] {
    while (i < text.size() && isListSpace(text[i])) ++i;
  };
  skipSpace();
  bool need_value = false;  // after a comma a value must follow
  while (i < text.size() || need_value) {
    const std::size_t start = i;
    while (i < text.size() && text[i] != ',' && !isListSpace(text[i])) ++i;
    if (i == start) return "value " + std::to_string(values.size() + 1) + " is empty";
    double value = 0.0;
    if (auto error = parseNumber(text.substr(start, i - start), value)) return error;
    if (!std::isfinite(value)) {
      return "value " + std::to_string(values.size() + 1) + " is not finite";
    }
    values.push_back(value);
    skipSpace();
    need_value = i < text.size() && text[i] == ',';
    if (need_value) {
      ++i;
      skipSpace();
    }
  }
  if (values.size() != count) {
    return "expected " + std::to_string(count) + " numbers, got " + std::to_string(values.size());
  }
  return std::nullopt;
}

}  // namespace teleloco::cli
