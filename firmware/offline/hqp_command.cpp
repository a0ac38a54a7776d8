#include "firmware/offline/hqp_command.h"

#include <CLI/CLI.hpp>
#include <cstddef>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "control/hqp/general_rows.h"
#include "control/hqp/solver.h"
#include "firmware/offline/hqp_json.h"
#include "firmware/offline/json_writer.h"
#include "firmware/offline/line_output.h"
#include "firmware/offline/number_list.h"

namespace teleloco::cli {
namespace {

constexpr std::string_view kPrefix = "teleloco hqp: ";

struct HqpArguments {
  bool warm = false;
};

/// The solver the lines share, and the output buffer.
class HqpPrinter {
 public:
  explicit HqpPrinter(bool warm) : warm_(warm) {}

  /// The answer line for input; valid until the next call.
  const std::string& solve(const HqpInput& input) {
    // A cold start makes each answer depend on its line only, whatever came before.
    if (!warm_) solver_.reset();
    const hqp::Result& r = solver_.solve(input.problem);
    json_.begin();
    json_.string("status", hqp::toString(r.status));
    json_.array("x", {r.x.data(), static_cast<std::size_t>(input.variables)});
    json_.array("objectives",
                std::span<const double>(r.objectives)
                    .first(static_cast<std::size_t>(input.problem.problem.level_count)));
    json_.number("iterations", r.iterations);
    return json_.end();
  }

  /// The line standing in for a malformed input line, so that the output stays line-aligned.
  const std::string& error(std::string_view message) {
    json_.begin();
    json_.string("error", message);
    return json_.end();
  }

 private:
  const bool warm_;
  hqp::ConstrainedSolver solver_;
  JsonObjectWriter json_;
};

// Flushed at once, so that a program driving the command line by line gets each answer before
// it sends the next line.
bool isBlank(std::string_view line) {
  for (const char c : line) {
    if (!isListSpace(c)) return false;
  }
  return true;
}

int runHqp(const HqpArguments& args) {
  // Both hold fixed-capacity matrices for every level: on the heap, allocated once.
  auto input = std::make_unique<HqpInput>();
  auto printer = std::make_unique<HqpPrinter>(args.warm);
  std::string line;
  std::size_t line_number = 0;
  std::size_t failed = 0;
  while (std::getline(std::cin, line)) {
    ++line_number;
    if (isBlank(line)) continue;
    if (auto error = parseHqpProblem(line, *input)) {
      const std::string message = "line " + std::to_string(line_number) + ": " + *error;
      std::cerr << kPrefix << message << '\n';
      ++failed;
      if (!writeLine(kPrefix, printer->error(message))) return kExitBadInput;
      continue;
    }
    if (!writeLine(kPrefix, printer->solve(*input))) return kExitBadInput;
  }
  return finishLines(kPrefix, failed);
}

// The capacities come from the solver, so that the help cannot drift from them.
std::string helpFooter() {
  static_assert(kUnboundedRow == 1e20, "the help gives the default of lo and hi");
  static_assert(hqp::kMaxMagnitude == 1e100, "the help gives the largest number the solver takes");
  std::string text =
      "Reads one problem per line of standard input, a JSON object:\n"
      "  {\"lower\":[...], \"upper\":[...], \"C\":[[...],...], \"lo\":[...], \"hi\":[...],\n"
      "   \"levels\":[{\"tasks\":[{\"A\":[[...],...], \"b\":[...], \"w\":1}, ...], \"damping\":0}, "
      "...]}\n"
      "n = the length of lower = the length of upper, 1 to ";
  text += std::to_string(hqp::kVars);
  text +=
      " variables; every row of A and C has n\n"
      "numbers. Level k (the first has the highest priority) minimises\n"
      "  sum_i w_i |A_i x - b_i|^2 + damping^2 |x|^2   over its tasks i\n"
      "subject to lower <= x <= upper, lo <= C x <= hi and the optima of the levels above.\n";
  text += "At most " + std::to_string(hqp::kMaxLevels) + " levels, " +
          std::to_string(hqp::kMaxRows) + " rows per level (all its tasks together) and " +
          std::to_string(hqp::kMaxGeneralRows) + " rows of C.\n";
  text +=
      "Optional: C with lo and hi (each defaults to -1e20 or +1e20 for every row), w (default 1,\n"
      "> 0), damping (default 0, >= 0). Unknown fields are errors. Every number is at most 1e100\n"
      "in magnitude, and so is the norm of C, of each level's rows and of its b (each task's\n"
      "scaled by sqrt(w)).\n"
      "Prints one line per non-blank input line:\n"
      "  {\"status\":\"ok\", \"x\":[...n], \"objectives\":[f_1, ...], \"iterations\":N}\n"
      "where f_k = sum_i w_i |A_i x - b_i|^2 over the tasks of level k (without damping) and\n"
      "status is ok, iteration_limit (x is the best feasible point found), infeasible_constraints\n"
      "(lo <= C x <= hi cannot hold within the bounds: x minimises the violation), or another\n"
      "solver status. A malformed line prints {\"error\":\"line N: ...\"} instead (indices in\n"
      "messages count from 0) and the same message on stderr. Each line is solved from a cold\n"
      "start unless --warm is given.\n"
      "Exit codes: 0 ok, 1 some input line was malformed.";
  return text;
}

}  // namespace

Subcommand addHqpCommand(CLI::App& parent) {
  auto args = std::make_shared<HqpArguments>();
  CLI::App* app = parent.add_subcommand(
      "hqp", "Solve hierarchical QPs read as JSON lines from stdin, one JSON answer per line");
  app->footer(helpFooter());
  app->add_flag("--warm", args->warm,
                "Warm-start each line from the previous answer, as the control loop does");

  return {app, [args] { return runHqp(*args); }};
}

}  // namespace teleloco::cli
