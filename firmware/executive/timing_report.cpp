#include "firmware/executive/timing_report.h"

#include <cmath>
#include <cstdio>

namespace teleloco::exec {

nlohmann::json toJson(const LatencyHistogram& h) {
  return {{"count", h.count()},
          {"mean_us", h.meanMicroseconds()},
          {"p50_us", h.quantileMicroseconds(0.5)},
          {"p99_us", h.quantileMicroseconds(0.99)},
          {"p999_us", h.quantileMicroseconds(0.999)},
          {"max_us", h.maxMicroseconds()},
          {"overflows", h.overflows()}};
}

nlohmann::json toJson(const LoopTiming& t) {
  return {{"wake_latency", toJson(t.wake)}, {"execution", toJson(t.execution)}, {"overruns", t.overruns}};
}

std::string quantileText(const LatencyHistogram& h, double q) {
  char text[32];
  const hal::Nanoseconds edge = hal::Nanoseconds(LatencyHistogram::kBuckets) * LatencyHistogram::kBucketWidth;
  if (h.quantile(q) > edge) {
    std::snprintf(text, sizeof text, "> %.0f us", 1e-3 * double(edge));
  } else {
    std::snprintf(text, sizeof text, "<= %.0f us", h.quantileMicroseconds(q));
  }
  return text;
}

std::string summaryLine(const char* what, const LatencyHistogram& h) {
  char line[220];
  std::snprintf(line, sizeof line, "%-18s n %-8llu p50 %s  p99 %s  p99.9 %s  max %.1f us", what,
                static_cast<unsigned long long>(h.count()), quantileText(h, 0.5).c_str(), quantileText(h, 0.99).c_str(),
                quantileText(h, 0.999).c_str(), h.maxMicroseconds());
  return line;
}

std::string asciiHistogram(const LatencyHistogram& h, int max_rows) {
  std::size_t last = 0;
  for (std::size_t k = 0; k < LatencyHistogram::kBuckets; ++k) {
    if (h.bucket(k) > 0) last = k;
  }
  const std::size_t rows = std::min<std::size_t>(last + 1, static_cast<std::size_t>(std::max(max_rows, 2) - 1));
  std::uint64_t rest = h.overflows();
  for (std::size_t k = rows; k <= last; ++k) rest += h.bucket(k);
  const double scale = 50.0 / std::log10(double(h.count()) + 1.0);
  std::string text;
  char row[160];
  auto bar = [&](std::uint64_t n) { return std::string(std::size_t(std::lround(std::log10(double(n) + 1.0) * scale)), '#'); };
  for (std::size_t k = 0; k < rows; ++k) {
    std::snprintf(row, sizeof row, "%5zu us %9llu %s\n", k, static_cast<unsigned long long>(h.bucket(k)),
                  bar(h.bucket(k)).c_str());
    text += row;
  }
  if (rest > 0) {
    std::snprintf(row, sizeof row, ">=%3zu us %9llu %s\n", rows, static_cast<unsigned long long>(rest), bar(rest).c_str());
    text += row;
  }
  return text;
}

}  // namespace teleloco::exec
