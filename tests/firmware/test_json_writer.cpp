#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

#include "firmware/offline/json_writer.h"

namespace teleloco::cli {
namespace {

TEST(JsonObjectWriter, WritesAnEmptyObject) {
  JsonObjectWriter json;
  json.begin();
  EXPECT_EQ(json.end(), "{}");
}

TEST(JsonObjectWriter, WritesNumbersArraysAndRows) {
  JsonObjectWriter json;
  json.begin();
  json.number("a", 1.0);
  const std::vector<double> b = {0.1, -2.5e-10};
  json.array("b", b);
  const std::vector<double> c = {1, 2, 3, 4, 5, 6};
  json.rows("c", c, 3);
  EXPECT_EQ(json.end(), R"({"a":1,"b":[0.1,-2.5e-10],"c":[[1,2,3],[4,5,6]]})");
}

TEST(JsonObjectWriter, WritesNonFiniteValuesAsNull) {
  JsonObjectWriter json;
  json.begin();
  const std::vector<double> v = {std::numeric_limits<double>::quiet_NaN(),
                                 -std::numeric_limits<double>::infinity()};
  json.array("v", v);
  EXPECT_EQ(json.end(), R"({"v":[null,null]})");
}

TEST(JsonObjectWriter, NumbersReadBackExactly) {
  const std::vector<double> values = {1.0 / 3.0, std::nextafter(1.0, 2.0), 6.02214076e23,
                                      std::numeric_limits<double>::denorm_min(), -1e-300};
  for (const double value : values) {
    JsonObjectWriter json;
    json.begin();
    json.number("x", value);
    const std::string& text = json.end();
    const std::string digits = text.substr(5, text.size() - 6);  // {"x":...}
    double back = 0.0;
    std::from_chars(digits.data(), digits.data() + digits.size(), back);
    EXPECT_EQ(back, value) << text;
  }
}

TEST(JsonObjectWriter, BeginStartsAFreshObject) {
  JsonObjectWriter json;
  json.begin();
  json.number("a", 1.0);
  json.end();
  json.begin();
  json.number("b", 2.0);
  EXPECT_EQ(json.end(), R"({"b":2})");
}

}  // namespace
}  // namespace teleloco::cli
