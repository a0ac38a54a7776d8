// The loop's timing as printed and written: quantiles as bucket edges, the tail past the last
// bucket said as such (never as a quantile equal to the maximum), the JSON fields, the histogram.
#include <gtest/gtest.h>

#include <string>

#include "firmware/executive/timing_report.h"

namespace teleloco::exec {
namespace {

TEST(TimingReport, QuantilesPastTheLastBucketSayTheyArePastIt) {
  LatencyHistogram h;
  for (int k = 0; k < 60; ++k) h.add(20 * hal::kMillisecond);  // a slow machine: most ticks ≥ 1 ms
  for (int k = 0; k < 40; ++k) h.add(400'000);
  EXPECT_EQ(quantileText(h, 0.3), "<= 401 us");
  EXPECT_EQ(quantileText(h, 0.5), "> 1000 us");
  const std::string line = summaryLine("tick", h);
  EXPECT_NE(line.find("p50 > 1000 us"), std::string::npos) << line;
  EXPECT_NE(line.find("max 20000.0 us"), std::string::npos) << line;
}

TEST(TimingReport, JsonCarriesEveryFigure) {
  LoopTiming t;
  t.wake.add(3'500);
  t.execution.add(12'000);
  t.execution.add(2 * hal::kMillisecond);
  t.overruns = 1;
  const nlohmann::json j = toJson(t);
  EXPECT_EQ(j["wake_latency"]["count"], 1);
  EXPECT_EQ(j["wake_latency"]["p50_us"], 4.0);
  EXPECT_EQ(j["execution"]["overflows"], 1);
  EXPECT_EQ(j["execution"]["max_us"], 2000.0);
  EXPECT_EQ(j["overruns"], 1);
}

TEST(TimingReport, TheHistogramHasARowPerMicrosecondAndTheRestSummed) {
  LatencyHistogram h;
  h.add(1'200);
  h.add(1'700);
  h.add(5'000);
  h.add(50'000);
  const std::string text = asciiHistogram(h, 4);  // rows 0, 1, 2 µs and ≥ 3 µs
  EXPECT_NE(text.find("    1 us         2 "), std::string::npos) << text;
  EXPECT_NE(text.find(">=  3 us         2 "), std::string::npos) << text;
}

}  // namespace
}  // namespace teleloco::exec
