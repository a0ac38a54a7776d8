#include "firmware/telemetry/csv_log_writer.h"

#include <chrono>
#include <stdexcept>

#include "hal/linux/thread_name.h"

namespace teleloco::exec {
namespace {

// One description of the columns serves the header and the lines, so they cannot disagree.
template <class Visitor>
void visitColumns(const TelemetryRecord& r, Visitor&& v) {
  auto group = [&](const char* name, const auto& values) {
    for (std::size_t i = 0; i < values.size(); ++i) v(name, int(i), double(values[i]));
  };
  v("time", -1, hal::toSeconds(r.time));
  v("control_mode", -1, r.control_mode);
  v("motion_mode", -1, r.motion_mode);
  v("hqp_status", -1, r.hqp_status);
  v("holding", -1, r.holding);
  v("link_state", -1, r.link_state);
  v("faults", -1, r.faults);
  v("epoch", -1, r.epoch);
  v("reference_bounded", -1, r.reference_bounded);
  v("joints_bounded", -1, r.joints_bounded);
  v("hqp_iterations", -1, r.hqp_iterations);
  group("base_twist", r.base_twist);
  group("wheel", r.wheels);
  group("q", r.q);
  group("qd_star", r.qd_star);
  group("tau", r.tau);
  group("tip", r.tip);
  group("tip_quat", r.tip_quaternion);
  group("ref", r.reference);
  group("base_pose", r.base_pose);
  v("m", -1, r.manipulability);
  v("error_position", -1, r.error_position);
  v("error_rotation", -1, r.error_rotation);
  group("objective", r.objectives);
  v("arm_success_rate", -1, r.arm_success_rate);
  v("arm_states_lost", -1, double(r.arm_states_lost));
  v("base_drive_error", -1, r.base_drive_error);
  v("link_round_trip", -1, r.link_round_trip);
  v("link_success_rate", -1, r.link_success_rate);
  v("link_age", -1, r.link_age);
  v("follower_state_age", -1, r.follower_state_age);
  group("truth_tip", r.truth_tip);
  group("truth_base", r.truth_base);
}

}  // namespace

std::string csvHeader() {
  std::string line;
  visitColumns(TelemetryRecord{}, [&](const char* name, int index, double) {
    if (!line.empty()) line += ',';
    line += name;
    if (index >= 0) line += std::to_string(index);
  });
  return line;
}

std::string csvLine(const TelemetryRecord& record) {
  std::string line;
  char buffer[32];
  visitColumns(record, [&](const char*, int, double value) {
    if (!line.empty()) line += ',';
    std::snprintf(buffer, sizeof buffer, "%.9g", value);
    line += buffer;
  });
  return line;
}

CsvLogWriter::CsvLogWriter(const std::string& path, TelemetryRing& ring)
    : path_(path), ring_(ring), file_(std::fopen(path.c_str(), "w")) {
  if (!file_) throw std::runtime_error(path + ": cannot open for writing");
  std::fprintf(file_, "%s\n", csvHeader().c_str());
}

CsvLogWriter::~CsvLogWriter() { stop(); }

void CsvLogWriter::start() {
  running_ = true;
  thread_ = std::thread([this] {
    hal::nameThisThread("tl-csv-writer");
    while (running_.load()) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
}

void CsvLogWriter::drain() {
  TelemetryRecord record;
  while (ring_.pop(record)) {
    std::fprintf(file_, "%s\n", csvLine(record).c_str());
    ++written_;
  }
}

void CsvLogWriter::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
  if (file_) {
    drain();
    std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace teleloco::exec
