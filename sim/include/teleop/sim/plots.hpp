// PNG plots of a run drawn by gnuplot (Debian gnuplot-nox) from log.csv: task-space
// traces, error norms, torques, forces. Writes DIR/plots.gp and runs it; a missing
// gnuplot is reported on stderr and leaves the CSV and summary intact.
#pragma once

#include <string>
#include <vector>

#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

// Shared by every plot writer: 1-based column of `name` in the CSV header (0 if absent),
// a gnuplot single-quoted string, and writing DIR/<stem>.gp then running gnuplot on it
// (stderr to DIR/<stem>.err). True when gnuplot succeeded.
[[nodiscard]] int gnuplot_column(const std::vector<std::string>& header, const std::string& name);
[[nodiscard]] std::string gnuplot_quoted(const std::string& s);
bool run_gnuplot(const std::string& dir, const std::string& stem, const std::string& script);

// Returns true when gnuplot ran successfully.
bool write_plots(const std::string& dir, const std::vector<std::string>& header, const Scenario& sc);

}  // namespace teleop::sim
