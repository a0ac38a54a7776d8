#include "firmware/sim/truth_trace.h"

#include <cmath>
#include <fstream>

namespace teleloco::simrun {

TruthTrace::TruthTrace(double seconds)
    : limit_(static_cast<std::size_t>(std::ceil(std::max(seconds, 0.0) * 100.0)) + 2) {
  samples_.reserve(limit_);
}

void TruthTrace::record(const TruthSample& sample) {
  if (samples_.size() == limit_) {
    ++dropped_;
    return;
  }
  samples_.push_back(sample);
}

std::string TruthTrace::writeCsv(const std::string& path) const {
  std::ofstream out(path);
  if (!out) return path + ": cannot write";
  out << "time,truth_tip0,truth_tip1,truth_tip2,truth_base0,truth_base1,truth_base2,m\n";
  out.precision(9);
  for (const TruthSample& s : samples_) {
    out << s.time << ',' << s.tip.x() << ',' << s.tip.y() << ',' << s.tip.z() << ',' << s.base.x() << ','
        << s.base.y() << ',' << s.base.z() << ',' << s.manipulability << '\n';
  }
  out.flush();
  return out ? std::string() : path + ": write failed";
}

}  // namespace teleloco::simrun
