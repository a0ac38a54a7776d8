#include "firmware/offline/model_command.h"

#include <CLI/CLI.hpp>
#include <cstddef>
#include <iostream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "control/model/data.h"
#include "control/model/model.h"
#include "control/model/model_builder.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "firmware/data_paths.h"
#include "firmware/offline/json_writer.h"
#include "firmware/offline/line_output.h"
#include "firmware/offline/number_list.h"

namespace teleloco::cli {
namespace {

constexpr std::string_view kPrefix = "teleloco model: ";

struct ModelArguments {
  std::string urdf = shippedFile("models/panda/panda.urdf");
  std::string root_link;
  std::string tip_link;
  std::string q;
  std::string qd;
  bool batch = false;
  CLI::Option* q_option = nullptr;
  CLI::Option* qd_option = nullptr;
};

template <typename Derived>
std::span<const double> coefficients(const Eigen::PlainObjectBase<Derived>& m) {
  return {m.data(), static_cast<std::size_t>(m.size())};
}

// Eigen stores matrices column by column; the output is row by row.
template <int kRows, int kCols>
Eigen::Matrix<double, kRows, kCols, Eigen::RowMajor> rowMajor(
    const Eigen::Matrix<double, kRows, kCols>& m) {
  return m;
}

/// The loaded model with the one Data every evaluation reuses, and the output buffer.
class ModelPrinter {
 public:
  explicit ModelPrinter(Model model) : model_(std::move(model)), data_(std::make_unique<Data>()) {}

  /// The JSON line for (q, q̇); valid until the next call.
  const std::string& evaluate(const VecN& q, const VecN& qd) {
    updateModel(model_, *data_, q, qd);
    const Data& d = *data_;
    json_.begin();
    json_.array("q", coefficients(q));
    json_.array("T", coefficients(rowMajor(d.oMtip.matrix())));
    json_.rows("J", coefficients(rowMajor(d.J)), kDof);
    json_.array("jdot_qd", coefficients(d.Jdot_qd));
    json_.array("g", coefficients(d.g));
    json_.array("c", coefficients(d.c));
    json_.rows("H", coefficients(rowMajor(d.H)), kDof);
    json_.number("m", d.m);
    json_.array("grad_m", coefficients(d.grad_m));
    json_.number("m_dyn", d.m_dyn);
    return json_.end();
  }

 private:
  const Model model_;
  std::unique_ptr<Data> data_;  // large: on the heap, allocated once
  JsonObjectWriter json_;
};

std::optional<ModelPrinter> loadPrinter(const ModelArguments& args) {
  try {
    return ModelPrinter(loadUrdfModel(args.urdf, {args.root_link, args.tip_link}));
  } catch (const ModelError& e) {
    std::cerr << kPrefix << e.what() << '\n';
    return std::nullopt;
  }
}

/// Parses the option's value into out; reports and returns false when it is malformed.
bool parseJointVector(std::string_view name, std::string_view text, VecN& out) {
  std::vector<double> values;
  if (auto error = parseNumbers(text, kDof, values)) {
    std::cerr << kPrefix << name << ": " << *error << '\n';
    return false;
  }
  out = Eigen::Map<const VecN>(values.data());
  return true;
}

int runSingle(const ModelArguments& args) {
  if (args.q_option->count() == 0) {
    std::cerr << kPrefix << "--q is required unless --batch is given (see --help)\n";
    return kExitBadInput;
  }
  VecN q = VecN::Zero();
  VecN qd = VecN::Zero();
  bool ok = parseJointVector("--q", args.q, q);
  // Report a bad --qd as well, so that one run shows every argument error.
  if (args.qd_option->count() != 0) ok = parseJointVector("--qd", args.qd, qd) && ok;
  if (!ok) return kExitBadInput;

  std::optional<ModelPrinter> printer = loadPrinter(args);
  if (!printer) return kExitModelError;
  return writeLine(kPrefix, printer->evaluate(q, qd)) ? kExitOk : kExitBadInput;
}

bool isSkipped(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && isListSpace(line[i])) ++i;
  return i == line.size() || line[i] == '#';
}

int runBatch(const ModelArguments& args) {
  std::optional<ModelPrinter> printer = loadPrinter(args);
  if (!printer) return kExitModelError;

  std::vector<double> values;
  std::string line;
  std::size_t line_number = 0;
  std::size_t failed = 0;
  while (std::getline(std::cin, line)) {
    ++line_number;
    if (isSkipped(line)) continue;
    if (auto error = parseNumbers(line, 2 * kDof, values)) {
      std::cerr << kPrefix << "line " << line_number << ": " << *error
                << " (q1..q7 then qd1..qd7)\n";
      ++failed;
      continue;
    }
    const VecN q = Eigen::Map<const VecN>(values.data());
    const VecN qd = Eigen::Map<const VecN>(values.data() + kDof);
    if (!writeLine(kPrefix, printer->evaluate(q, qd))) return kExitBadInput;
  }
  return finishLines(kPrefix, failed);
}

}  // namespace

Subcommand addModelCommand(CLI::App& parent) {
  auto args = std::make_shared<ModelArguments>();
  CLI::App* app = parent.add_subcommand(
      "model", "Evaluate the robot model at (q, qd) and print one JSON object per line");
  app->footer(
      "Prints one JSON object per line with the keys q, T (tip pose, 4x4 row-major), J (6 rows\n"
      "of 7), jdot_qd, g, c (C qd), H (7 rows of 7), m, grad_m and m_dyn.\n"
      "With --batch, reads lines of 14 numbers (q then qd, separated by commas and/or\n"
      "whitespace) from standard input; blank lines and lines starting with '#' are skipped, and\n"
      "a bad line is reported on stderr and skipped.\n"
      "Exit codes: 0 ok, 1 bad argument or input line, 2 the model could not be loaded.");

  app->add_option("--urdf", args->urdf, "URDF file of the arm")
      ->type_name("FILE")
      ->capture_default_str();
  app->add_option("--root", args->root_link, "Root link of the chain (default: the URDF's root)")
      ->type_name("LINK");
  app->add_option("--tip", args->tip_link, "Tip link of the chain (default: the URDF's leaf)")
      ->type_name("LINK");
  CLI::Option* batch = app->add_flag("--batch", args->batch, "Read (q, qd) lines from stdin");
  args->q_option = app->add_option("--q", args->q, "Joint positions q1,...,q7 [rad]")
                       ->type_name("LIST")
                       ->excludes(batch);
  args->qd_option = app->add_option("--qd", args->qd, "Joint velocities [rad/s] (default: 0)")
                        ->type_name("LIST")
                        ->excludes(batch);

  return {app, [args] { return args->batch ? runBatch(*args) : runSingle(*args); }};
}

}  // namespace teleloco::cli
