#include "teleop/sim/plots.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace teleop::sim {

int gnuplot_column(const std::vector<std::string>& h, const std::string& name) {
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] == name) return static_cast<int>(i) + 1;
  return 0;
}

std::string gnuplot_quoted(const std::string& s) { return "'" + s + "'"; }

bool run_gnuplot(const std::string& dir, const std::string& stem, const std::string& script_text) {
  const std::string script = dir + "/" + stem + ".gp";
  std::ofstream(script) << script_text;
  const std::string err = dir + "/" + stem + ".err";
  const std::string cmd = "gnuplot " + gnuplot_quoted(script) + " 2>" + gnuplot_quoted(err);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "teleop_sim: gnuplot failed (rc=%d), see %s\n", rc, err.c_str());
    return false;
  }
  return true;
}

namespace {
int col(const std::vector<std::string>& h, const std::string& name) { return gnuplot_column(h, name); }
std::string quoted(const std::string& s) { return gnuplot_quoted(s); }
}  // namespace

bool write_plots(const std::string& dir, const std::vector<std::string>& h, const Scenario& sc) {
  const char* axes[] = {"x", "y", "z"};
  const int nx = col(h, "s_X_z") ? 3 : 2;
  const bool teleop = sc.mode == Mode::kTeleoperation;
  std::ostringstream g;
  g << "set datafile separator ','\n"
    << "set terminal pngcairo noenhanced size 1200,900 font ',10'\n"
    << "set key outside right\nset grid\nset xlabel 't [s]'\n";
  // Task-space traces.
  g << "set output " << quoted(dir + "/traces.png") << "\n"
    << "set multiplot layout " << nx << ",1 title " << quoted(sc.name + ": tip positions (leader vs follower)") << "\n";
  for (int i = 0; i < nx; ++i) {
    const std::string a = axes[i];
    g << "set ylabel '" << a << " [m]'\nplot " << quoted(dir + "/log.csv")
      << " every ::1 using 1:" << col(h, "ref_" + a) << " w l lw 2 t '" << (teleop ? "X_r" : "X_d")
      << "', '' every ::1 using 1:" << col(h, "s_X_" + a) << " w l lw 2 t 'X_s'\n";
  }
  g << "unset multiplot\n";
  // Errors.
  std::ostringstream er, es;
  for (int i = 0; i < nx; ++i) {
    er << (i ? "+" : "") << "column(" << col(h, std::string("r_e_") + axes[i]) << ")**2";
    es << (i ? "+" : "") << "column(" << col(h, std::string("s_e_") + axes[i]) << ")**2";
  }
  g << "set output " << quoted(dir + "/errors.png") << "\nset ylabel '[m]'\nset title "
    << quoted(sc.name + ": error norms") << "\nplot " << quoted(dir + "/log.csv")
    << " every ::1 using 1:" << col(h, "sync_error") << " w l lw 2 t '||X_s - X_r|| (undelayed)'";
  if (teleop) g << ", '' every ::1 using 1:(sqrt(" << er.str() << ")) w l t '||e_r||'";
  g << ", '' every ::1 using 1:(sqrt(" << es.str() << ")) w l t '||e_s||'\n";
  // Torques.
  g << "set output " << quoted(dir + "/torques.png") << "\nset ylabel 'torque [Nm]'\nset title "
    << quoted(sc.name + ": commanded torques") << "\nplot ";
  bool first = true;
  for (const auto& name : h) {
    if (name.find("_tau") == std::string::npos) continue;
    if (!teleop && name.rfind("r_", 0) == 0) continue;
    g << (first ? "" : ", ") << quoted(dir + "/log.csv") << " every ::1 using 1:" << col(h, name) << " w l t '" << name
      << "'";
    first = false;
  }
  g << "\n";
  // Forces.
  g << "set output " << quoted(dir + "/forces.png") << "\nset ylabel 'force [N]'\nset title "
    << quoted(sc.name + ": operator force F_h and contact force F_e") << "\nplot ";
  for (int i = 0; i < nx; ++i) {
    g << (i ? ", " : "") << quoted(dir + "/log.csv") << " every ::1 using 1:" << col(h, std::string("Fh_") + axes[i])
      << " w l t 'F_h," << axes[i] << "', '' every ::1 using 1:" << col(h, std::string("Fe_") + axes[i])
      << " w l dt 2 t 'F_e," << axes[i] << "'";
  }
  g << "\nunset output\n";
  return run_gnuplot(dir, "plots", g.str());
}

}  // namespace teleop::sim
