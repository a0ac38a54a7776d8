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
  if (ns.empty()) return;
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

/// Prints "slow / fast" median ratio if both ran.
inline void printRatio(const std::string& label, const std::string& slow, const std::string& fast) {
  const auto& all = summaries();
  const auto a = all.find(slow);
  const auto b = all.find(fast);
  if (a == all.end() || b == all.end() || b->second.median_ns <= 0.0) return;
  std::printf("%s: %.2fx (median %s / median %s)\n", label.c_str(),
              a->second.median_ns / b->second.median_ns, slow.c_str(), fast.c_str());
}

/// Prints a median beside its target (issue 13's figures), so a reader sees met / not met.
inline void printMedianTarget(const std::string& name, double target_us) {
  const auto it = summaries().find(name);
  if (it == summaries().end()) return;
  const double median_us = it->second.median_ns / 1e3;
  std::printf("target: %s median %.3f us <= %.3f us: %s\n", name.c_str(), median_us, target_us,
              median_us <= target_us ? "met" : "NOT met");
}

inline void printTailTarget(const std::string& name, double target_us) {
  const auto it = summaries().find(name);
  if (it == summaries().end()) return;
  const double p99_us = it->second.p99_ns / 1e3;
  std::printf("target: %s p99 %.3f us <= %.3f us: %s\n", name.c_str(), p99_us, target_us,
              p99_us <= target_us ? "met" : "NOT met");
}

/// The same for a slow / fast median ratio that must reach `target`.
inline void printRatioTarget(const std::string& slow, const std::string& fast, double target) {
  const auto& all = summaries();
  const auto a = all.find(slow);
  const auto b = all.find(fast);
  if (a == all.end() || b == all.end() || b->second.median_ns <= 0.0) return;
  const double ratio = a->second.median_ns / b->second.median_ns;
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
