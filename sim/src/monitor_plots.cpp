#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "teleop/sim/monitoring.hpp"
#include "teleop/sim/plots.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

namespace {
int col(const std::vector<std::string>& h, const std::string& name) { return gnuplot_column(h, name); }
std::string quoted(const std::string& s) { return gnuplot_quoted(s); }
}  // namespace

bool write_monitor_plot(const std::string& dir, const std::vector<std::string>& h, const Scenario& sc) {
  if (!col(h, "V_1")) return false;
  const std::string csv = quoted(dir + "/log.csv");
  std::ostringstream g;
  g << "set datafile separator ','\n"
    << "set terminal pngcairo noenhanced size 1200,1000 font ',10'\n"
    << "set key outside right\nset grid\nset xlabel 't [s]'\n"
    << "set output " << quoted(dir + "/monitor.png") << "\n"
    << "set multiplot layout 3,1 title "
    << quoted(sc.name + ": storage functions (" + (sc.monitoring.supervise ? "supervised" : "unsupervised") + ")")
    << "\n"
    << "set ylabel '[J]'\nset logscale y\n"
    << "plot " << csv << " every ::1 using 1:(column(" << col(h, "V_1") << ") > 0 ? column(" << col(h, "V_1")
    << ") : 1/0) w l lw 2 t 'V_1', '' every ::1 using 1:(column(" << col(h, "V_1_bound") << ") > 0 ? column("
    << col(h, "V_1_bound") << ") : 1/0) w l dt 2 lw 2 t 'bound: V_1(t0) + int(xi - z^TQz + unmodelled + F_in^T r)'\n"
    << "set ylabel '||z||'\n"
    << "plot " << csv << " every ::1 using 1:" << col(h, "z_norm")
    << " w l lw 2 t '||z||', '' every ::1 using 1:(column(" << col(h, "bound_radius") << ") >= 0 ? column("
    << col(h, "bound_radius") << ") : 1/0) w l dt 2 t 'radius r'\n"
    << "unset logscale y\nset ylabel 'mode / lambda'\nset yrange [-0.2:*]\n"
    << "plot " << csv << " every ::1 using 1:" << col(h, "mode_r")
    << " w steps t 'mode leader (0 sync 1 run 2 degr 3 hold 4 fault)', '' every ::1 using 1:" << col(h, "mode_s")
    << " w steps dt 2 t 'mode follower', '' every ::1 using 1:" << col(h, "lambda") << " w l lw 2 t 'lambda'\n"
    << "unset multiplot\nunset output\n";
  return run_gnuplot(dir, "monitor", g.str());
}

}  // namespace teleop::sim
