#pragma once
/// @file number_list.h
/// Parsing of number lists typed by people or written by scripts ("0.1, -0.2 3e-1"), independent
/// of the locale.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace teleloco::cli {

/// Parses text as exactly `count` finite numbers into values (replacing its contents). Numbers are
/// separated by one comma and/or whitespace; an empty field ("1,,2", a trailing comma) is an
/// error, so that a missing value is never silently skipped. Returns the error message, if any,
/// e.g. "'abc' is not a number", "value 3 is not finite", "expected 7 numbers, got 6".
[[nodiscard]] std::optional<std::string> parseNumbers(std::string_view text, std::size_t count,
                                                      std::vector<double>& values);

/// True for the characters the number lists treat as whitespace.
bool isListSpace(char c);

}  // namespace teleloco::cli
