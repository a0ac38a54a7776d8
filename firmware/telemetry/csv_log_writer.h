#pragma once
/// @file csv_log_writer.h
/// The non-real-time end of the telemetry: a writer thread that drains the SPSC ring into a CSV
/// file. Numbers are printed with %.9g, so the same records give the same bytes.

#include <atomic>
#include <cstdio>
#include <string>
#include <thread>

#include "firmware/telemetry/spsc_ring.h"
#include "firmware/telemetry/telemetry_record.h"

namespace teleloco::exec {

inline constexpr std::size_t kTelemetryCapacity = 4096;
using TelemetryRing = SpscRing<TelemetryRecord, kTelemetryCapacity>;

/// The CSV header line (no newline).
std::string csvHeader();
/// One record as a CSV line (no newline).
std::string csvLine(const TelemetryRecord& record);

class CsvLogWriter {
 public:
  /// Opens path for writing (throws std::runtime_error naming the file if it cannot) and writes
  /// the header; start() launches the thread.
  CsvLogWriter(const std::string& path, TelemetryRing& ring);
  ~CsvLogWriter();
  CsvLogWriter(const CsvLogWriter&) = delete;
  CsvLogWriter& operator=(const CsvLogWriter&) = delete;

  void start();
  /// Drains what is left, joins the thread and closes the file. Idempotent.
  void stop();
  std::size_t written() const { return written_.load(); }

 private:
  void drain();

  std::string path_;
  TelemetryRing& ring_;
  std::FILE* file_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::size_t> written_{0};
};

}  // namespace teleloco::exec
