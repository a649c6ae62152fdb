// PNG plots of a run drawn by gnuplot (Debian gnuplot-nox) from log.csv: task-space
// traces, error norms, torques, forces. Writes DIR/plots.gp and runs it; a missing
// gnuplot is reported on stderr and leaves the CSV and summary intact.
#pragma once

#include <string>
#include <vector>

#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

// Returns true when gnuplot ran successfully.
bool write_plots(const std::string& dir, const std::vector<std::string>& header, const Scenario& sc);

}  // namespace teleop::sim
