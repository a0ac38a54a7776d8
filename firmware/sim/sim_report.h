#pragma once
/// @file sim_report.h
/// What `teleloco sim` leaves behind after the run (never from the loop): metrics.json, the
/// summary table on stdout, and the Fig. 5-style plots drawn by gnuplot from log.csv.

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "firmware/sim/sim_run.h"

namespace teleloco::simrun {

/// The referee's measures of an experiment (Tables I–II), as `teleloco sim` and `teleloco world`
/// report them.
nlohmann::json experimentMetrics(const SimExperiment& experiment);

/// The metrics of the run as one JSON document (pretty-printed).
std::string metricsJson(const SimRun& run, const SimSummary& summary);

/// A short human-readable table of the same.
void printSummary(std::ostream& out, const SimRun& run, const SimSummary& summary);

/// Writes DIR/plots.gp and runs gnuplot on it, producing DIR/tip_xy.png (tip x, y over time with
/// the target), DIR/tip_path.png (the path in the plane) and DIR/manipulability.png. Returns an
/// empty string on success, else what went wrong (the run's other outputs stay valid).
std::string drawPlots(const SimRun& run);
/// The same from any CSV with the columns time, truth_tip0..2 and m (the robot's log, or
/// `teleloco world`'s world.csv); with_mode: it has control_mode too (drawn with m).
std::string drawPlots(const std::string& dir, const std::string& csv, Experiment experiment,
                      const sim::SceneLayout& layout, bool with_mode);

const char* toString(Experiment experiment);
const char* toString(exec::OperatorInterface interface);

}  // namespace teleloco::simrun
