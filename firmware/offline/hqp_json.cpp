#include "firmware/offline/hqp_json.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

namespace teleloco::cli {
namespace {

using nlohmann::json;
using TaskMatrix = hqp::LevelMatrix<hqp::kVars>;

// The capacities as sizes, to compare with the input's.
constexpr std::size_t kVars = hqp::kVars;
constexpr std::size_t kMaxLevels = hqp::kMaxLevels;
constexpr std::size_t kMaxRows = hqp::kMaxRows;
constexpr std::size_t kMaxGeneralRows = hqp::kMaxGeneralRows;

/// A malformed field. Thrown where it is found and turned into the message at the top, so that
/// each check is one statement.
class FieldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw FieldError(path.empty() ? what : path + ": " + what);
}

std::string member(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string element(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// "upper[2] < lower[2]": two fields that disagree.
[[noreturn]] void failOrder(std::string_view high, std::string_view low, std::size_t index) {
  throw FieldError(element(std::string(high), index) + " < " + element(std::string(low), index));
}

std::string counted(std::size_t count, std::string_view noun) {
  return std::to_string(count) + " " + std::string(noun) + (count == 1 ? "" : "s");
}

// Shortest round-trip form, as in the output.
std::string formatNumber(double value) {
  std::array<char, 32> buffer;
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return {buffer.data(), result.ptr};
}

// What the input holds where something else was expected: "an array", "a string", "null".
std::string describe(const json& value) {
  if (value.is_null()) return "null";
  if (value.is_object()) return "an object";
  if (value.is_array()) return "an array";
  return std::string("a ") + value.type_name();
}

// Unknown fields are errors: a misspelt optional field ("dampnig") would otherwise be ignored
// without a word and its default used.
void requireObject(const json& value, const std::string& path,
                   std::initializer_list<std::string_view> fields) {
  if (!value.is_object()) fail(path, "expected an object, got " + describe(value));
  for (auto it = value.begin(); it != value.end(); ++it) {
    if (std::find(fields.begin(), fields.end(), it.key()) == fields.end()) {
      fail(path, "unknown field \"" + it.key() + "\"");
    }
  }
}

const json* find(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

const json& require(const json& object, const char* key, const std::string& path) {
  const json* value = find(object, key);
  if (value == nullptr) fail(member(path, key), "missing");
  return *value;
}

double readNumber(const json& value, const std::string& path) {
  if (!value.is_number()) fail(path, "expected a number, got " + describe(value));
  const double number = value.get<double>();
  if (!std::isfinite(number)) fail(path, "is not finite");
  if (std::abs(number) > hqp::kMaxMagnitude) {
    fail(path, formatNumber(number) + " is beyond " + formatNumber(hqp::kMaxMagnitude) +
                   " in magnitude, the largest number the solver takes");
  }
  return number;
}

template <typename Derived>
std::string normBeyondRange(const Eigen::MatrixBase<Derived>& m) {
  // Plain norm() cannot overflow here: readNumber bounds each entry by 1e100 and sqrt(w) by
  // 1e50, so no square exceeds 1e300. (Eigen 3.4's stableNorm asserts on these row-major
  // matrices of fixed width.) Three digits: the message says how far out, not the value.
  std::array<char, 32> norm;
  std::snprintf(norm.data(), norm.size(), "%.3g", m.norm());
  return " have norm " + std::string(norm.data()) + " together, beyond " +
         formatNumber(hqp::kMaxMagnitude);
}

std::vector<double> readNumbers(const json& value, const std::string& path) {
  if (!value.is_array()) fail(path, "expected an array of numbers, got " + describe(value));
  std::vector<double> numbers;
  for (std::size_t i = 0; i < value.size(); ++i) {
    numbers.push_back(readNumber(value[i], element(path, i)));
  }
  return numbers;
}

// The number of rows of an array of rows; the caller checks it against its capacity before
// anything is stored.
std::size_t rowCount(const json& value, const std::string& path) {
  if (!value.is_array()) fail(path, "expected an array of rows, got " + describe(value));
  return value.size();
}

// Reads the rows of value, each of n numbers, into the leading columns of m (the rest zero).
template <typename Matrix>
void readRows(const json& value, const std::string& path, std::size_t n, Matrix& m) {
  m.setZero(static_cast<Eigen::Index>(value.size()), hqp::kVars);
  for (std::size_t r = 0; r < value.size(); ++r) {
    const json& row = value[r];
    if (!row.is_array()) {
      fail(path, "row " + std::to_string(r) + " is " + describe(row) + ", expected an array");
    }
    if (row.size() != n) {
      fail(path, "row " + std::to_string(r) + " has " + counted(row.size(), "number") +
                     ", expected " + std::to_string(n));
    }
    for (std::size_t c = 0; c < n; ++c) {
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          readNumber(row[c], element(element(path, r), c));
    }
  }
}

void readBounds(const json& root, HqpInput& input) {
  const std::vector<double> lower = readNumbers(require(root, "lower", ""), "lower");
  if (lower.empty()) fail("lower", "is empty, expected 1 to " + std::to_string(kVars));
  if (lower.size() > kVars) {
    fail("lower", "has " + counted(lower.size(), "number") + ", at most " + std::to_string(kVars) +
                      " variables are supported");
  }
  const std::vector<double> upper = readNumbers(require(root, "upper", ""), "upper");
  if (upper.size() != lower.size()) {
    fail("upper", "has " + counted(upper.size(), "number") + ", expected " +
                      std::to_string(lower.size()) + " (the length of lower)");
  }
  hqp::Problem& p = input.problem.problem;
  p.lower.setZero();
  p.upper.setZero();
  for (std::size_t i = 0; i < lower.size(); ++i) {
    if (upper[i] < lower[i]) failOrder("upper", "lower", i);
    p.lower[static_cast<Eigen::Index>(i)] = lower[i];
    p.upper[static_cast<Eigen::Index>(i)] = upper[i];
  }
  input.variables = static_cast<int>(lower.size());
}

// lo or hi: the given numbers, one per row of C, or `fallback` for every row.
hqp::GeneralVector readRowBounds(const json& root, const char* key, Eigen::Index rows,
                                 double fallback) {
  hqp::GeneralVector bounds = hqp::GeneralVector::Constant(rows, fallback);
  const json* value = find(root, key);
  if (value == nullptr) return bounds;
  const std::vector<double> numbers = readNumbers(*value, key);
  if (numbers.size() != static_cast<std::size_t>(rows)) {
    fail(key, "has " + counted(numbers.size(), "number") + ", expected " + std::to_string(rows) +
                  " (the rows of C)");
  }
  for (Eigen::Index i = 0; i < rows; ++i) bounds[i] = numbers[static_cast<std::size_t>(i)];
  return bounds;
}

void readGeneralRows(const json& root, HqpInput& input) {
  hqp::ConstrainedProblem& cp = input.problem;
  const json* C = find(root, "C");
  if (C == nullptr) {
    for (const char* key : {"lo", "hi"}) {
      if (find(root, key) != nullptr) fail(key, "given without C");
    }
    return;
  }
  const std::size_t rows = rowCount(*C, "C");
  if (rows > kMaxGeneralRows) {
    fail("C", "has " + counted(rows, "row") + ", at most " + std::to_string(kMaxGeneralRows) +
                  " are supported");
  }
  readRows(*C, "C", static_cast<std::size_t>(input.variables), cp.C);
  if (!hqp::normInRange(cp.C)) fail("C", "its rows" + normBeyondRange(cp.C));
  cp.lo = readRowBounds(root, "lo", cp.C.rows(), -kUnboundedRow);
  cp.hi = readRowBounds(root, "hi", cp.C.rows(), kUnboundedRow);
  for (Eigen::Index i = 0; i < cp.C.rows(); ++i) {
    if (cp.hi[i] < cp.lo[i]) failOrder("hi", "lo", static_cast<std::size_t>(i));
  }
}

void readTask(const json& task, const std::string& path, int level, std::size_t n,
              hqp::Problem& p) {
  requireObject(task, path, {"A", "b", "w"});
  const std::string a_path = member(path, "A");
  const json& a = require(task, "A", path);
  const std::size_t rows = rowCount(a, a_path);
  if (rows == 0) fail(a_path, "has no rows");
  // Within capacity: the level's rows were counted before any task was read.
  TaskMatrix A;
  readRows(a, a_path, n, A);
  const std::vector<double> b = readNumbers(require(task, "b", path), member(path, "b"));
  if (b.size() != rows) {
    fail(member(path, "b"), "has " + counted(b.size(), "number") + ", expected " +
                                std::to_string(rows) + " (the rows of A)");
  }
  double w = 1.0;
  if (const json* weight = find(task, "w")) {
    w = readNumber(*weight, member(path, "w"));
    if (w <= 0.0) fail(member(path, "w"), "must be > 0, got " + formatNumber(w));
  }
  hqp::LevelVector b_vector(static_cast<Eigen::Index>(rows));
  for (std::size_t i = 0; i < rows; ++i) b_vector[static_cast<Eigen::Index>(i)] = b[i];
  if (!p.addTask(level, A, b_vector, w)) fail(path, "exceeds the solver's capacity");
}

void readLevel(const json& level, const std::string& path, int index, std::size_t n,
               hqp::Problem& p) {
  requireObject(level, path, {"tasks", "damping"});
  const std::string tasks_path = member(path, "tasks");
  const json& tasks = require(level, "tasks", path);
  if (!tasks.is_array()) fail(tasks_path, "expected an array of tasks, got " + describe(tasks));
  if (tasks.empty()) fail(tasks_path, "is empty, expected at least one task");
  // Count the rows first so that the capacity error names the level, not whichever task
  // happens to cross the limit; malformed tasks count zero and are reported when read.
  std::size_t rows = 0;
  for (const json& task : tasks) {
    const json* a = task.is_object() ? find(task, "A") : nullptr;
    if (a != nullptr && a->is_array()) rows += a->size();
  }
  if (rows > kMaxRows) {
    fail(tasks_path, "have " + counted(rows, "row") + " together, at most " +
                         std::to_string(kMaxRows) + " are supported per level");
  }
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    readTask(tasks[t], element(tasks_path, t), index, n, p);
  }
  if (const json* damping = find(level, "damping")) {
    const double mu = readNumber(*damping, member(path, "damping"));
    if (mu < 0.0) fail(member(path, "damping"), "must be >= 0, got " + formatNumber(mu));
    p.levels[static_cast<std::size_t>(index)].damping = mu;
  }
  // The solver's range is on norms (hqp::kMaxMagnitude): each task's rows count scaled by sqrt(w).
  const hqp::Level& read = p.levels[static_cast<std::size_t>(index)];
  if (!hqp::normInRange(read.A)) {
    fail(tasks_path, "the rows of A (each task's scaled by sqrt(w))" + normBeyondRange(read.A));
  }
  if (!hqp::normInRange(read.b)) {
    fail(tasks_path, "the numbers of b (each task's scaled by sqrt(w))" + normBeyondRange(read.b));
  }
}

void readLevels(const json& root, HqpInput& input) {
  const json& levels = require(root, "levels", "");
  if (!levels.is_array()) fail("levels", "expected an array of levels, got " + describe(levels));
  if (levels.size() > kMaxLevels) {
    fail("levels", "has " + counted(levels.size(), "level") + ", at most " +
                       std::to_string(kMaxLevels) + " are supported");
  }
  for (std::size_t k = 0; k < levels.size(); ++k) {
    readLevel(levels[k], element("levels", k), static_cast<int>(k),
              static_cast<std::size_t>(input.variables), input.problem.problem);
  }
}

// nlohmann's messages start with "[json.exception.parse_error.101] parse error at line 1,
// column 7: "; the line number is the caller's, and the column is given separately.
std::string description(const json::exception& e, bool has_position) {
  const std::string_view what = e.what();
  const std::size_t tag_end = what.find("] ");
  std::string_view text = tag_end == std::string_view::npos ? what : what.substr(tag_end + 2);
  if (has_position) {
    const std::size_t colon = text.find(": ");
    if (colon != std::string_view::npos) text.remove_prefix(colon + 2);
  }
  return std::string(text);
}

}  // namespace

std::optional<std::string> parseHqpProblem(std::string_view text, HqpInput& input) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return "not JSON at column " + std::to_string(e.byte) + ": " + description(e, true);
  } catch (const json::exception& e) {
    return "cannot read JSON: " + description(e, false);  // e.g. a number too large for a double
  }
  input = HqpInput{};
  try {
    requireObject(root, "", {"lower", "upper", "C", "lo", "hi", "levels"});
    readBounds(root, input);
    readGeneralRows(root, input);
    readLevels(root, input);
  } catch (const FieldError& e) {
    return e.what();
  }
  return std::nullopt;
}

}  // namespace teleloco::cli
