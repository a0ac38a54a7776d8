#pragma once
/// @file hqp_json.h
/// Reading of one `teleloco hqp` problem from its JSON text into the solver's fixed-size problem.
/// Only this file's implementation knows the JSON library, so control/ never sees it.

#include <optional>
#include <string>
#include <string_view>

#include "control/hqp/general_rows.h"

namespace teleloco::cli {

/// The default of a missing lo or hi: far beyond any real row value, yet finite as the solver
/// requires.
inline constexpr double kUnboundedRow = 1e20;

struct HqpInput {
  /// Variables beyond `variables` are pinned at zero (lower = upper = 0, zero columns).
  hqp::ConstrainedProblem problem;
  int variables = 0;  ///< n, the variables the line gave (1 ≤ n ≤ hqp::kVars)
};

/// Parses text as one problem object (format in the `hqp` subcommand's help) into input, which
/// is overwritten. Returns the error, naming the field with 0-based indices, e.g.
/// "levels[1].tasks[0].A: row 2 has 3 numbers, expected 4" or "upper[2] < lower[2]".
[[nodiscard]] std::optional<std::string> parseHqpProblem(std::string_view text, HqpInput& input);

}  // namespace teleloco::cli
