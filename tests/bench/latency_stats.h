#pragma once
/// @file latency_stats.h
/// Per-call latency inside a Google Benchmark loop: every call is timed on its own, so the
/// program can print the median and the tail (p99, max), not just a mean, and compare
/// implementations measured in the same run.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace teleloco::bench {

struct LatencySummary {
  double median_ns = 0.0;
  double p99_ns = 0.0;
  double max_ns = 0.0;
  std::size_t samples = 0;
};

/// Summaries of every benchmark that ran, by name, for the closing table.
inline std::map<std::string, LatencySummary>& summaries() {
  static std::map<std::string, LatencySummary> all;
  return all;
}

/// Sorts per-call times [ns], sets the benchmark's counters and keeps the summary under label.
inline void summarize(benchmark::State& state, const std::string& label, std::vector<double>& ns) {
  if (ns.empty() || state.error_occurred()) return;  // a benchmark that gave up reports no figures
  std::sort(ns.begin(), ns.end());
  LatencySummary s;
  s.samples = ns.size();
  s.median_ns = ns[ns.size() / 2];
  s.p99_ns = ns[std::min(ns.size() - 1, ns.size() * 99 / 100)];
  s.max_ns = ns.back();
  state.counters["median_ns"] = s.median_ns;
  state.counters["p99_ns"] = s.p99_ns;
  state.counters["max_ns"] = s.max_ns;
  summaries()[label] = s;
}

/// Runs `call` once per benchmark iteration, timing each call; the summary is kept under label.
/// `prepare` runs before each call, untimed.
template <typename Prepare, typename Call>
void timeEachCall(benchmark::State& state, const std::string& label, Prepare&& prepare, Call&& call) {
  std::vector<double> ns;
  ns.reserve(1 << 20);
  for (auto _ : state) {
    prepare();
    const auto t0 = std::chrono::steady_clock::now();
    call();
    const auto t1 = std::chrono::steady_clock::now();
    if (state.error_occurred()) break;  // the call gave up (bounded): no more iterations
    if (ns.size() < ns.capacity()) {
      ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
  }
  summarize(state, label, ns);
}

template <typename Call>
void timeEachCall(benchmark::State& state, const std::string& label, Call&& call) {
  timeEachCall(state, label, [] {}, std::forward<Call>(call));
}

inline void printSummaryTable() {
  std::printf("\n%-40s %12s %12s %12s %10s\n", "per-call latency", "median [us]", "p99 [us]",
              "max [us]", "samples");
  for (const auto& [name, s] : summaries()) {
    std::printf("%-40s %12.3f %12.3f %12.3f %10zu\n", name.c_str(), s.median_ns / 1e3,
                s.p99_ns / 1e3, s.max_ns / 1e3, s.samples);
  }
}

/// The summary kept under name, or null if that benchmark did not run.
inline const LatencySummary* summaryOf(const std::string& name) {
  const auto it = summaries().find(name);
  return it == summaries().end() ? nullptr : &it->second;
}

/// slow / fast of the medians; 0 if either did not run.
inline double medianRatio(const std::string& slow, const std::string& fast) {
  const LatencySummary* a = summaryOf(slow);
  const LatencySummary* b = summaryOf(fast);
  return a != nullptr && b != nullptr && b->median_ns > 0.0 ? a->median_ns / b->median_ns : 0.0;
}

/// Prints "slow / fast" median ratio if both ran.
inline void printRatio(const std::string& label, const std::string& slow, const std::string& fast) {
  const double ratio = medianRatio(slow, fast);
  if (ratio <= 0.0) return;
  std::printf("%s: %.2fx (median %s / median %s)\n", label.c_str(), ratio, slow.c_str(), fast.c_str());
}

/// Prints one latency figure of a benchmark (its median or p99) beside its target (issue 13's),
/// so a reader sees met / not met.
inline void printLatencyTarget(const std::string& name, const char* figure,
                               double LatencySummary::*field, double target_us) {
  const LatencySummary* s = summaryOf(name);
  if (s == nullptr) return;
  const double us = s->*field / 1e3;
  std::printf("target: %s %s %.3f us <= %.3f us: %s\n", name.c_str(), figure, us, target_us,
              us <= target_us ? "met" : "NOT met");
}

/// The same for a slow / fast median ratio that must reach `target`.
inline void printRatioTarget(const std::string& slow, const std::string& fast, double target) {
  const double ratio = medianRatio(slow, fast);
  if (ratio <= 0.0) return;
  std::printf("target: %s / %s %.2fx >= %.1fx: %s\n", slow.c_str(), fast.c_str(), ratio, target,
              ratio >= target ? "met" : "NOT met");
}

/// The benchmark programs' main: run, then the per-call table.
inline int runBenchmarks(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  printSummaryTable();
  return 0;
}

}  // namespace teleloco::bench
