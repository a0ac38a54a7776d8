#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "firmware/offline/number_list.h"

namespace teleloco::cli {
namespace {

// The error for text with `count` expected numbers, or "" if it parses.
std::string errorFor(const std::string& text, std::size_t count = 3) {
  std::vector<double> values;
  return parseNumbers(text, count, values).value_or("");
}

TEST(NumberList, AcceptsCommasAndWhitespaceInAnyMix) {
  std::vector<double> values;
  ASSERT_EQ(parseNumbers(" 1, -2\t+3e-1  4,5 ,6\r\n", 6, values), std::nullopt);
  EXPECT_EQ(values, (std::vector<double>{1.0, -2.0, 0.3, 4.0, 5.0, 6.0}));
}

TEST(NumberList, ReadsDecimalsExactly) {
  std::vector<double> values;
  ASSERT_EQ(parseNumbers("0.1,2.5e-300,-0", 3, values), std::nullopt);
  EXPECT_EQ(values[0], 0.1);
  EXPECT_EQ(values[1], 2.5e-300);
  EXPECT_TRUE(std::signbit(values[2]));
}

TEST(NumberList, RejectsEmptyFieldsInsteadOfSkippingThem) {
  EXPECT_EQ(errorFor("1,,2"), "value 2 is empty");
  EXPECT_EQ(errorFor("1,2,"), "value 3 is empty");
  EXPECT_EQ(errorFor(",1,2"), "value 1 is empty");
}

TEST(NumberList, RejectsWhatIsNotANumber) {
  EXPECT_EQ(errorFor("1,abc,3"), "'abc' is not a number");
  EXPECT_EQ(errorFor("1,2,3x"), "'3x' is not a number");
  EXPECT_EQ(errorFor("0x10,1,2"), "'0x10' is not a number");
  EXPECT_EQ(errorFor("+-1,1,2"), "'+-1' is not a number");
  EXPECT_EQ(errorFor("1;2;3"), "'1;2;3' is not a number");
}

TEST(NumberList, RejectsNonFiniteAndOutOfRangeValues) {
  EXPECT_EQ(errorFor("1,2,nan"), "value 3 is not finite");
  EXPECT_EQ(errorFor("inf,2,3"), "value 1 is not finite");
  EXPECT_EQ(errorFor("1,-inf,3"), "value 2 is not finite");
  EXPECT_EQ(errorFor("1,2,1e999"), "'1e999' is out of range");
}

TEST(NumberList, ChecksTheCount) {
  EXPECT_EQ(errorFor("", 7), "expected 7 numbers, got 0");
  EXPECT_EQ(errorFor("1 2 3 4 5 6", 7), "expected 7 numbers, got 6");
  // A decimal comma is not a decimal point, whatever the locale.
  EXPECT_EQ(errorFor("0,5", 1), "expected 1 numbers, got 2");
}

}  // namespace
}  // namespace teleloco::cli
