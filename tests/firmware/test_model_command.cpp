// `teleloco model`, run as a child process exactly as a user or a script runs it.

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tests/firmware/json_reader.h"
#include "tests/firmware/run_program.h"
#include "tests/support/source_dir.h"

namespace teleloco::test {
namespace {

const std::string kZeros = "0,0,0,0,0,0,0";
const std::string kQ = "0.1,-0.4,0.2,-2.0,0.3,1.6,0.7";
const std::string kQd = "0.5,-0.3,0.2,0.4,-0.6,0.1,0.9";

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

// The output of a successful single call: one line, one object.
std::string singleCall(const std::vector<std::string>& args) {
  const ProgramResult r = runTeleloco(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "not exactly one line: " << r.out;
  return r.out.substr(0, r.out.find('\n'));
}

// Rows of an array of arrays of numbers, checking the shape.
std::vector<std::vector<double>> rows(const JsonValue& value, std::size_t n_rows,
                                      std::size_t n_cols) {
  EXPECT_EQ(value.kind, JsonValue::Kind::kArray);
  EXPECT_EQ(value.items.size(), n_rows);
  std::vector<std::vector<double>> out;
  for (const JsonValue& row : value.items) {
    out.push_back(row.numbers());
    EXPECT_EQ(out.back().size(), n_cols);
  }
  return out;
}

TEST(ModelCommand, PrintsOneObjectWithEveryQuantity) {
  const JsonValue json = parseJson(singleCall({"model", "--q", kZeros}));
  EXPECT_EQ(json.keys, (std::vector<std::string>{"q", "T", "J", "jdot_qd", "g", "c", "H", "m",
                                                 "grad_m", "m_dyn"}));
  EXPECT_EQ(json.at("q").numbers().size(), 7u);
  EXPECT_EQ(json.at("T").numbers().size(), 16u);
  rows(json.at("J"), 6, 7);
  EXPECT_EQ(json.at("jdot_qd").numbers().size(), 6u);
  EXPECT_EQ(json.at("g").numbers().size(), 7u);
  EXPECT_EQ(json.at("c").numbers().size(), 7u);
  rows(json.at("H"), 7, 7);
  EXPECT_EQ(json.at("m").kind, JsonValue::Kind::kNumber);
  EXPECT_EQ(json.at("grad_m").numbers().size(), 7u);
  EXPECT_EQ(json.at("m_dyn").kind, JsonValue::Kind::kNumber);
}

TEST(ModelCommand, MatchesPandaForwardKinematicsAtZero) {
  const JsonValue json = parseJson(singleCall({"model", "--q", kZeros}));
  // Flange 0.107 m below link 7, pointing down; link 7 is 0.088 m in front of the base axis.
  const std::vector<double> expected_T = {1, 0, 0, 0.088, 0, -1, 0, 0, 0, 0, -1, 0.926, 0, 0, 0, 1};
  const std::vector<double> T = json.at("T").numbers();
  ASSERT_EQ(T.size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_NEAR(T[i], expected_T[i], 1e-12) << "T[" << i << "]";
  EXPECT_EQ((std::vector<double>(T.begin() + 12, T.end())), (std::vector<double>{0, 0, 0, 1}));

  // Joint 1 turns about the base z axis: the tip moves along y at 0.088 m/rad.
  const auto J = rows(json.at("J"), 6, 7);
  const std::vector<double> expected_column = {0, 0.088, 0, 0, 0, 1};
  for (std::size_t r = 0; r < 6; ++r) EXPECT_NEAR(J[r][0], expected_column[r], 1e-12) << r;

  // q̇ defaults to zero: no velocity-dependent terms.
  for (const double v : json.at("jdot_qd").numbers()) EXPECT_NEAR(v, 0.0, 1e-12);
  for (const double v : json.at("c").numbers()) EXPECT_NEAR(v, 0.0, 1e-12);
}

TEST(ModelCommand, EchoesQExactlyAndUsesQd) {
  const JsonValue json = parseJson(singleCall({"model", "--q", kQ, "--qd", kQd}));
  EXPECT_EQ(json.at("q").numbers(), (std::vector<double>{0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.7}));
  double c_norm = 0.0;
  for (const double v : json.at("c").numbers()) c_norm += v * v;
  EXPECT_GT(c_norm, 1e-8);
  const auto H = rows(json.at("H"), 7, 7);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_GT(H[i][i], 0.0);
    for (std::size_t j = 0; j < 7; ++j) EXPECT_NEAR(H[i][j], H[j][i], 1e-12);
  }
  EXPECT_GT(json.at("m").number, 0.0);
}

TEST(ModelCommand, AcceptsANegativeFirstValueAsASeparateArgument) {
  const std::string q = "-0.5,0,0,-1.5,0,1.5,0";
  EXPECT_EQ(singleCall({"model", "--q", q}), singleCall({"model", "--q=" + q}));
}

TEST(ModelCommand, DefaultsAreTheProjectPandaFromBaseToFlange) {
  const std::string urdf = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";
  EXPECT_EQ(singleCall({"model", "--q", kQ}),
            singleCall({"model", "--urdf", urdf, "--root", "panda_link0", "--tip", "panda_link8",
                        "--q", kQ, "--qd", kZeros}));
}

TEST(ModelCommand, HelpShowsTheDefaultUrdf) {
  const ProgramResult r = runTeleloco({"model", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("models/panda/panda.urdf"), std::string::npos) << r.out;
}

TEST(ModelCommandBatch, LinesGiveTheSameObjectsAsSingleCalls) {
  const std::string input = "# q then qd\n" + kZeros + "," + kZeros + "\n\n" + kQ + "," + kQd +
                            "\r\n   \n"
                            "  0.3 0.2 0.1 -1.0 0.0 1.0 0.5    0 0 0 0 0 0 1\n";
  const ProgramResult r = runTeleloco({"model", "--batch"}, input);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> expected = {
      singleCall({"model", "--q", kZeros}), singleCall({"model", "--q", kQ, "--qd", kQd}),
      singleCall({"model", "--q", "0.3,0.2,0.1,-1.0,0.0,1.0,0.5", "--qd", "0,0,0,0,0,0,1"})};
  EXPECT_EQ(splitLines(r.out), expected);
}

TEST(ModelCommandBatch, ABadLineIsReportedAndTheOthersStillPrinted) {
  const std::string input = kZeros + "," + kZeros + "\n" + kQ + "\n" + kQ + "," + kQd + "\n";
  const ProgramResult r = runTeleloco({"model", "--batch"}, input);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("line 2: expected 14 numbers, got 7"), std::string::npos) << r.err;
  EXPECT_EQ(splitLines(r.out),
            (std::vector<std::string>{singleCall({"model", "--q", kZeros}),
                                      singleCall({"model", "--q", kQ, "--qd", kQd})}));
}

TEST(ModelCommandBatch, EmptyInputPrintsNothing) {
  const ProgramResult r = runTeleloco({"model", "--batch"}, "# nothing\n\n");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
}

// A failed call: non-zero exit, a message on stderr containing `message`, nothing on stdout.
void expectFailure(const std::vector<std::string>& args, int exit_code,
                   const std::string& message) {
  const ProgramResult r = runTeleloco(args);
  if (exit_code < 0) {
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.exit_code, -1) << "did not exit normally";
  } else {
    EXPECT_EQ(r.exit_code, exit_code);
  }
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

constexpr int kAnyFailure = -1;

TEST(ModelCommandErrors, WrongCount) {
  expectFailure({"model", "--q", "0,0,0,0,0,0"}, 1, "--q: expected 7 numbers, got 6");
  expectFailure({"model", "--q", kZeros, "--qd", kZeros + ",0"}, 1,
                "--qd: expected 7 numbers, got 8");
}

TEST(ModelCommandErrors, NotANumber) {
  expectFailure({"model", "--q", "0,abc,0,0,0,0,0"}, 1, "--q: 'abc' is not a number");
}

TEST(ModelCommandErrors, NotFinite) {
  expectFailure({"model", "--q", "0,0,nan,0,0,0,0"}, 1, "--q: value 3 is not finite");
  expectFailure({"model", "--q", kZeros, "--qd", "0,0,0,inf,0,0,0"}, 1,
                "--qd: value 4 is not finite");
}

TEST(ModelCommandErrors, MissingQ) { expectFailure({"model"}, 1, "--q is required"); }

TEST(ModelCommandErrors, ModelErrorsExitWithTwo) {
  expectFailure({"model", "--urdf", "/nonexistent/arm.urdf", "--q", kZeros}, 2,
                "/nonexistent/arm.urdf: cannot open");
  expectFailure({"model", "--tip", "no_such_link", "--q", kZeros}, 2,
                "no link named 'no_such_link'");
}

TEST(ModelCommandErrors, CommandLineErrorsFromCli11) {
  expectFailure({"model", "--q", kZeros, "--bogus"}, kAnyFailure, "--bogus");
  expectFailure({"model", "--batch", "--q", kZeros}, kAnyFailure, "excludes");
  expectFailure({}, kAnyFailure, "subcommand");
}

}  // namespace
}  // namespace teleloco::test
