#pragma once
/// @file timing_report.h
/// The loop's timing as people read it: JSON for metrics.json and the programs' summaries, and a
/// cyclictest-style text summary with an ASCII histogram for `teleloco latency` and the end of a
/// run. After the loop only: these allocate.

#include <nlohmann/json.hpp>

#include <string>

#include "firmware/executive/latency_histogram.h"

namespace teleloco::exec {

/// {count, mean_us, p50_us, p99_us, p999_us, max_us, overflows}; quantiles are bucket edges.
nlohmann::json toJson(const LatencyHistogram& histogram);
/// {wake_latency: …, execution: …, overruns}
nlohmann::json toJson(const LoopTiming& timing);

/// "<= 12 us", or "> 1000 us" for a quantile past the last bucket (whose value, the maximum, says
/// nothing about the quantile itself).
std::string quantileText(const LatencyHistogram& histogram, double q);

/// One line: "<what>  n 10000  p50 ≤ 3 µs  p99 ≤ 12 µs  p99.9 ≤ 40 µs  max 85.2 µs".
std::string summaryLine(const char* what, const LatencyHistogram& histogram);

/// The histogram as text, one row per µs bucket from 0 to the last non-empty one (at most
/// max_rows rows; the rest summed into a last row), each with its count and a bar scaled by the
/// logarithm of the count, as cyclictest's histograms are read.
std::string asciiHistogram(const LatencyHistogram& histogram, int max_rows = 40);

}  // namespace teleloco::exec
