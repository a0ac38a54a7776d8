// `teleloco hqp`, run as a child process exactly as a user or a script runs it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "firmware/offline/json_writer.h"
#include "tests/firmware/run_program.h"

namespace teleloco::test {
namespace {

using nlohmann::json;

// Level 1 wants x1 + x2 = 4, out of reach in the unit box; level 2 wants (0.5, -0.5).
const std::string kPriorities =
    R"({"lower":[-1,-1],"upper":[1,1],"levels":[{"tasks":[{"A":[[1,1]],"b":[4]}]},)"
    R"({"tasks":[{"A":[[1,0],[0,1]],"b":[0.5,-0.5]}]}]})";
// Level 1 reachable (2 equations, 3 unknowns); level 2 picks the smallest such x.
const std::string kReachable =
    R"({"lower":[-2,-2,-2],"upper":[2,2,2],"levels":[{"tasks":[{"A":[[1,2,0],[0,1,-1]],)"
    R"("b":[1,0.5]}]},{"tasks":[{"A":[[1,0,0],[0,1,0],[0,0,1]],"b":[0,0,0]}],"damping":0}]})";
// The general row |x1 + x2| <= 1 keeps x from (3, 3).
const std::string kGeneralRow =
    R"({"lower":[-10,-10],"upper":[10,10],"C":[[1,1]],"lo":[-1],"hi":[1],)"
    R"("levels":[{"tasks":[{"A":[[1,0],[0,1]],"b":[3,3]}]}]})";

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

std::string joinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + '\n';
  return text;
}

// The output lines of a run that must succeed.
std::vector<std::string> solveLines(const std::vector<std::string>& lines,
                                    const std::vector<std::string>& options = {}) {
  std::vector<std::string> args = {"hqp"};
  args.insert(args.end(), options.begin(), options.end());
  const ProgramResult r = runTeleloco(args, joinLines(lines));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return splitLines(r.out);
}

// The answer to one problem, checking its shape.
json solve(const std::string& problem) {
  const std::vector<std::string> out = solveLines({problem});
  if (out.size() != 1) {
    ADD_FAILURE() << "expected one line, got " << out.size();
    return json::object();
  }
  const json answer = json::parse(out[0]);
  EXPECT_EQ(answer.size(), 4u) << out[0];
  EXPECT_TRUE(answer.at("status").is_string());
  EXPECT_TRUE(answer.at("iterations").is_number_integer());
  return answer;
}

std::vector<double> numbers(const json& value) { return value.get<std::vector<double>>(); }

TEST(HqpCommand, HigherLevelsHaveStrictPriority) {
  const json answer = solve(kPriorities);
  EXPECT_EQ(answer.at("status"), "ok");
  const std::vector<double> x = numbers(answer.at("x"));
  ASSERT_EQ(x.size(), 2u);
  EXPECT_NEAR(x[0], 1.0, 1e-12);
  EXPECT_NEAR(x[1], 1.0, 1e-12);
  const std::vector<double> f = numbers(answer.at("objectives"));
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0], 4.0, 1e-12);  // (1 + 1 - 4)²
  EXPECT_NEAR(f[1], 2.5, 1e-12);  // 0.5² + 1.5²
}

TEST(HqpCommand, AReachableLevelIsSolvedExactly) {
  const json answer = solve(kReachable);
  EXPECT_EQ(answer.at("status"), "ok");
  const std::vector<double> x = numbers(answer.at("x"));
  ASSERT_EQ(x.size(), 3u);
  EXPECT_NEAR(x[0] + 2 * x[1], 1.0, 1e-12);
  EXPECT_NEAR(x[1] - x[2], 0.5, 1e-12);
  const std::vector<double> f = numbers(answer.at("objectives"));
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0], 0.0, 1e-20);
  EXPECT_NEAR(f[1], x[0] * x[0] + x[1] * x[1] + x[2] * x[2], 1e-12);
  // The smallest solution is orthogonal to the nullspace direction (-2, 1, 1).
  EXPECT_NEAR(-2 * x[0] + x[1] + x[2], 0.0, 1e-12);
}

TEST(HqpCommand, GeneralRowsAreHard) {
  const json answer = solve(kGeneralRow);
  EXPECT_EQ(answer.at("status"), "ok");
  const std::vector<double> x = numbers(answer.at("x"));
  ASSERT_EQ(x.size(), 2u);
  EXPECT_NEAR(x[0], 0.5, 1e-12);
  EXPECT_NEAR(x[1], 0.5, 1e-12);
  const std::vector<double> f = numbers(answer.at("objectives"));
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0], 12.5, 1e-12);  // 2 · 2.5²
}

TEST(HqpCommand, MissingRowBoundsAreUnbounded) {
  // Only hi: the row caps x1 + x2 at 1 from above and nothing holds it from below.
  json problem = json::parse(kGeneralRow);
  problem.erase("lo");
  problem["levels"][0]["tasks"][0]["b"] = {-3, -3};
  const json answer = solve(problem.dump());
  EXPECT_EQ(answer.at("status"), "ok");
  EXPECT_NEAR(numbers(answer.at("objectives"))[0], 0.0, 1e-20);
}

TEST(HqpCommand, RowsThatCannotHoldAreReported) {
  json problem = json::parse(kGeneralRow);
  problem["lo"] = {25};
  problem["hi"] = {30};
  const json answer = solve(problem.dump());
  EXPECT_EQ(answer.at("status"), "infeasible_constraints");
  // x minimises the violation: as close to x1 + x2 = 25 as the box allows.
  const std::vector<double> x = numbers(answer.at("x"));
  EXPECT_NEAR(x[0] + x[1], 20.0, 1e-9);
}

TEST(HqpCommand, NoLevelsGivesAFeasiblePoint) {
  const json answer = solve(R"({"lower":[-1],"upper":[1],"C":[[1]],"lo":[0.5],"levels":[]})");
  EXPECT_EQ(answer.at("status"), "ok");
  const double x = numbers(answer.at("x")).at(0);
  EXPECT_GE(x, 0.5 - 1e-12);
  EXPECT_LE(x, 1.0);
  EXPECT_EQ(answer.at("objectives"), json::array());
}

TEST(HqpCommand, WeightsScaleTheTasksOfALevel) {
  const double w1 = 3.0;
  const double w2 = 0.5;
  const json problem = {
      {"lower", {-5, -5}},
      {"upper", {5, 5}},
      {"levels", json::array({{{"tasks", json::array({
                                             {{"A", {{1, 0}}}, {"b", {1}}, {"w", w1}},
                                             {{"A", {{1, 0}, {0, 1}}}, {"b", {-1, 2}}, {"w", w2}},
                                         })}}})}};
  const json answer = solve(problem.dump());
  EXPECT_EQ(answer.at("status"), "ok");
  const std::vector<double> x = numbers(answer.at("x"));
  ASSERT_EQ(x.size(), 2u);
  EXPECT_NEAR(x[0], (w1 * 1 + w2 * -1) / (w1 + w2), 1e-12);
  EXPECT_NEAR(x[1], 2.0, 1e-12);
  const double f =
      w1 * (x[0] - 1) * (x[0] - 1) + w2 * ((x[0] + 1) * (x[0] + 1) + (x[1] - 2) * (x[1] - 2));
  EXPECT_NEAR(numbers(answer.at("objectives")).at(0), f, 1e-12);
}

TEST(HqpCommand, SevenVariablesAreSupported) {
  const json problem = {
      {"lower", std::vector<double>(7, -1.0)},
      {"upper", std::vector<double>(7, 1.0)},
      {"levels", {{{"tasks", {{{"A", {std::vector<double>(7, 1.0)}}, {"b", {14}}}}}}}}};
  const json answer = solve(problem.dump());
  EXPECT_EQ(answer.at("x"), json(std::vector<double>(7, 1.0)));
  EXPECT_NEAR(numbers(answer.at("objectives")).at(0), 49.0, 1e-12);
}

TEST(HqpCommand, AMalformedLineKeepsTheOutputAligned) {
  json bad = json::parse(kPriorities);
  bad["lower"] = {0, 1};
  bad["upper"] = {1, 0.5};
  const ProgramResult r = runTeleloco({"hqp"}, joinLines({kPriorities, bad.dump(), kGeneralRow}));
  EXPECT_EQ(r.exit_code, 1);
  const std::vector<std::string> out = splitLines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  EXPECT_EQ(out[0], solveLines({kPriorities}).at(0));
  EXPECT_EQ(json::parse(out[1]), json({{"error", "line 2: upper[1] < lower[1]"}}));
  EXPECT_EQ(out[2], solveLines({kGeneralRow}).at(0));
  EXPECT_NE(r.err.find("teleloco hqp: line 2: upper[1] < lower[1]\n"), std::string::npos) << r.err;
}

TEST(HqpCommand, BlankLinesAreSkippedButCounted) {
  const ProgramResult r = runTeleloco({"hqp"}, "\n  \t\n" + kPriorities + "\n\r\n{\n");
  EXPECT_EQ(r.exit_code, 1);
  const std::vector<std::string> out = splitLines(r.out);
  ASSERT_EQ(out.size(), 2u) << r.out;
  EXPECT_EQ(out[0], solveLines({kPriorities}).at(0));
  EXPECT_EQ(json::parse(out[1]).at("error").get<std::string>().rfind("line 5: not JSON", 0), 0u)
      << out[1];
}

TEST(HqpCommand, EmptyInputPrintsNothing) {
  const ProgramResult r = runTeleloco({"hqp"}, "");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

// A sequence in which the active bounds change from line to line, as in a control loop.
std::vector<std::string> sequence() {
  std::vector<std::string> lines;
  for (int i = 0; i < 6; ++i) {
    json problem = json::parse(kPriorities);
    problem["levels"][0]["tasks"][0]["b"] = {2.5 - i};
    problem["levels"][1]["tasks"][0]["b"] = {0.3 * i - 0.5, 0.7 - 0.2 * i};
    lines.push_back(problem.dump());
  }
  lines.push_back(kReachable);
  lines.push_back(kGeneralRow);
  lines.push_back(kPriorities);
  return lines;
}

TEST(HqpCommand, ColdAnswersDoNotDependOnLineOrder) {
  std::vector<std::string> lines = sequence();
  const std::vector<std::string> forward = solveLines(lines);
  std::reverse(lines.begin(), lines.end());
  std::vector<std::string> backward = solveLines(lines);
  std::reverse(backward.begin(), backward.end());
  EXPECT_EQ(forward, backward);
}

TEST(HqpCommand, WarmStartsGiveTheColdOptima) {
  const std::vector<std::string> lines = sequence();
  const std::vector<std::string> cold = solveLines(lines);
  const std::vector<std::string> warm = solveLines(lines, {"--warm"});
  ASSERT_EQ(cold.size(), lines.size());
  ASSERT_EQ(warm.size(), lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json c = json::parse(cold[i]);
    const json w = json::parse(warm[i]);
    EXPECT_EQ(w.at("status"), c.at("status")) << i;
    const std::vector<double> fc = numbers(c.at("objectives"));
    const std::vector<double> fw = numbers(w.at("objectives"));
    ASSERT_EQ(fw.size(), fc.size()) << i;
    for (std::size_t k = 0; k < fc.size(); ++k) EXPECT_NEAR(fw[k], fc[k], 1e-9) << i << ", " << k;
  }
}

TEST(HqpCommand, HelpDocumentsTheFormatAndDefaults) {
  const ProgramResult r = runTeleloco({"hqp", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text :
       {"--warm", "\"levels\"", "-1e20", "+1e20", "1e100", "objectives", "Exit codes"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text;
  }
}

// A valid problem with one change made by edit.
template <typename Edit>
std::string edited(Edit edit) {
  json problem = json::parse(kPriorities);
  edit(problem);
  return problem.dump();
}

json rows(std::size_t count, std::size_t columns) {
  return json(std::vector<std::vector<double>>(count, std::vector<double>(columns, 1.0)));
}

TEST(HqpCommandErrors, EachMalformedLineNamesTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not JSON at column 2: syntax error"},
      {"[1,2]", "expected an object, got an array"},
      {R"({"lower":[1e400]})", "cannot read JSON: number overflow"},
      {edited([](json& p) { p.erase("levels"); }), "levels: missing"},
      {edited([](json& p) { p.erase("upper"); }), "upper: missing"},
      {edited([](json& p) { p["levels"] = 3; }),
       "levels: expected an array of levels, got a number"},
      {edited([](json& p) {
         p["levels"][1]["tasks"][0]["A"][1] = {1, 2, 3};
       }),
       "levels[1].tasks[0].A: row 1 has 3 numbers, expected 2"},
      {edited([](json& p) { p["levels"][0]["tasks"][0]["A"][0][1] = "x"; }),
       "levels[0].tasks[0].A[0][1]: expected a number, got a string"},
      {edited([](json& p) { p["levels"][0]["tasks"][0]["A"] = json::array(); }),
       "levels[0].tasks[0].A: has no rows"},
      {edited([](json& p) {
         p["levels"][0]["tasks"][0]["b"] = {1, 2};
       }),
       "levels[0].tasks[0].b: has 2 numbers, expected 1 (the rows of A)"},
      {edited([](json& p) { p["levels"][0]["tasks"][0]["b"] = "4"; }),
       "levels[0].tasks[0].b: expected an array of numbers, got a string"},
      {edited([](json& p) { p["levels"][0]["tasks"][0]["w"] = 0; }),
       "levels[0].tasks[0].w: must be > 0, got 0"},
      {edited([](json& p) { p["levels"][1]["tasks"][0]["w"] = -2.5; }),
       "levels[1].tasks[0].w: must be > 0, got -2.5"},
      {edited([](json& p) { p["levels"][0]["damping"] = -1; }),
       "levels[0].damping: must be >= 0, got -1"},
      {edited([](json& p) { p["levels"][0]["damping"] = 1e306; }),
       "levels[0].damping: 1e+306 is beyond 1e+100 in magnitude, the largest number the solver takes"},
      {edited([](json& p) { p["upper"][1] = 2e100; }),
       "upper[1]: 2e+100 is beyond 1e+100 in magnitude"},
      {edited([](json& p) {
         p["levels"][1]["tasks"][0]["b"][0] = 1e60;
         p["levels"][1]["tasks"][0]["w"] = 1e90;
       }),
       "levels[1].tasks: the numbers of b (each task's scaled by sqrt(w)) have norm 1e+105 together, "
       "beyond 1e+100"},
      {edited([](json& p) { p["levels"][0]["tasks"][0]["A"] = {{8e99, 8e99}}; }),
       "levels[0].tasks: the rows of A (each task's scaled by sqrt(w)) have norm 1.13e+100 together"
       ", beyond 1e+100"},
      {edited([](json& p) {
         p["C"] = {{8e99, 0}, {0, 8e99}};
       }),
       "C: its rows have norm 1.13e+100 together, beyond 1e+100"},
      {edited([](json& p) { p["levels"][0]["dampnig"] = 1; }),
       "levels[0]: unknown field \"dampnig\""},
      {edited([](json& p) { p["levels"][0]["tasks"] = json::array(); }),
       "levels[0].tasks: is empty, expected at least one task"},
      {edited([](json& p) { p["lower"] = std::vector<double>(8, -1.0); }),
       "lower: has 8 numbers, at most 7 variables are supported"},
      {edited([](json& p) { p["lower"] = json::array(); }), "lower: is empty"},
      {edited([](json& p) { p["upper"] = {1}; }),
       "upper: has 1 number, expected 2 (the length of lower)"},
      {edited([](json& p) {
         p["levels"][0]["tasks"] = {{{"A", rows(9, 2)}, {"b", std::vector<double>(9, 0.0)}},
                                    {{"A", rows(8, 2)}, {"b", std::vector<double>(8, 0.0)}}};
       }),
       "levels[0].tasks: have 17 rows together, at most 16 are supported per level"},
      {edited([](json& p) {
         const json level = p["levels"][0];  // a copy: push_back may move the elements
         for (int i = 0; i < 3; ++i) p["levels"].push_back(level);
       }),
       "levels: has 5 levels, at most 4 are supported"},
      {edited([](json& p) { p["C"] = rows(7, 2); }), "C: has 7 rows, at most 6 are supported"},
      {edited([](json& p) { p["C"] = {{1}}; }), "C: row 0 has 1 number, expected 2"},
      {edited([](json& p) { p["lo"] = {1}; }), "lo: given without C"},
      {edited([](json& p) {
         p["C"] = rows(1, 2);
         p["lo"] = {0, 0};
       }),
       "lo: has 2 numbers, expected 1 (the rows of C)"},
      {edited([](json& p) {
         p["C"] = rows(2, 2);
         p["lo"] = {0, 2};
         p["hi"] = {1, 1};
       }),
       "hi[1] < lo[1]"},
      {edited([](json& p) { p["levels"][0]["tasks"][0]["v"] = 1; }),
       "levels[0].tasks[0]: unknown field \"v\""},
  };
  std::vector<std::string> lines;
  for (const auto& c : cases) lines.push_back(c.first);
  const ProgramResult r = runTeleloco({"hqp"}, joinLines(lines));
  EXPECT_EQ(r.exit_code, 1);
  const std::vector<std::string> out = splitLines(r.out);
  const std::vector<std::string> err = splitLines(r.err);
  ASSERT_EQ(out.size(), cases.size()) << r.out;
  ASSERT_EQ(err.size(), cases.size() + 1) << r.err;  // and the count of rejected lines
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const json answer = json::parse(out[i]);
    ASSERT_EQ(answer.size(), 1u) << out[i];
    const std::string message = answer.at("error");
    const std::string expected = "line " + std::to_string(i + 1) + ": " + cases[i].second;
    EXPECT_EQ(message.rfind(expected, 0), 0u) << message << "\nexpected: " << expected;
    EXPECT_EQ(err[i], "teleloco hqp: " + message);
  }
}

TEST(HqpCommandErrors, OutputStaysValidJsonWhateverTheLineHolds) {
  // Invalid UTF-8 and a quote in what the JSON parser quotes back.
  const ProgramResult r = runTeleloco({"hqp"}, "\"\xff\\\n");
  EXPECT_EQ(r.exit_code, 1);
  const json answer = json::parse(splitLines(r.out).at(0));
  EXPECT_EQ(answer.at("error").get<std::string>().rfind("line 1: not JSON", 0), 0u);
}

TEST(JsonObjectWriterString, EscapesWhatJsonRequires) {
  cli::JsonObjectWriter writer;
  writer.begin();
  const std::string value = "a \"q\" \\ \n\t\r\x01 \xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82";
  writer.string("s", value);
  writer.number("n", 1.5);
  const std::string& text = writer.end();
  EXPECT_EQ(text.find('\n'), std::string::npos);
  const json parsed = json::parse(text);
  EXPECT_EQ(parsed.at("s"), value);
  EXPECT_EQ(parsed.at("n"), 1.5);
}

TEST(JsonObjectWriterString, ReplacesInvalidUtf8) {
  cli::JsonObjectWriter writer;
  writer.begin();
  // A stray continuation byte, an overlong '/', a surrogate, a truncated sequence.
  writer.string("s", "x\x80y\xc0\xafz\xed\xa0\x80w\xe2\x82");
  const json parsed = json::parse(writer.end());
  const std::string r = "\xef\xbf\xbd";
  EXPECT_EQ(parsed.at("s"), "x" + r + "y" + r + r + "z" + r + r + r + "w" + r + r);
}

}  // namespace
}  // namespace teleloco::test
