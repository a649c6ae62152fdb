// teleop_spacenavd_emulator: an emulated spacenavd on an AF_UNIX socket that plays a scripted
// 3-D mouse motion, so `teleop_leader --input spacemouse` runs without the device or the daemon.
#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "teleop/input/spacenavd_emulator.hpp"
#include "teleop/runtime/shutdown.hpp"

namespace {

struct Step {
  double at_s = 0.0;
  std::string what;  // motion | press | release | remove | add | drop | end
  std::array<int, 6> v{};
  int button = 0;
};

std::vector<Step> load_script(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  std::vector<Step> steps;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream ls(line);
    Step s;
    if (!(ls >> s.at_s)) continue;
    if (!(ls >> s.what))
      throw std::runtime_error(file + ":" + std::to_string(n) + ": expected an action after the time");
    bool ok = true;
    if (s.what == "motion") {
      for (int& x : s.v) ok = ok && static_cast<bool>(ls >> x);
    } else if (s.what == "press" || s.what == "release") {
      ok = static_cast<bool>(ls >> s.button);
    } else if (s.what != "remove" && s.what != "add" && s.what != "drop" && s.what != "end") {
      throw std::runtime_error(file + ":" + std::to_string(n) + ": unknown action '" + s.what +
                               "' (motion x y z rx ry rz | press N | release N | remove | add | drop | end)");
    }
    if (!ok) throw std::runtime_error(file + ":" + std::to_string(n) + ": missing numbers for '" + s.what + "'");
    if (!steps.empty() && s.at_s < steps.back().at_s)
      throw std::runtime_error(file + ":" + std::to_string(n) + ": times must not decrease");
    steps.push_back(s);
  }
  return steps;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"teleop_spacenavd_emulator: an emulated spacenavd (AF_UNIX protocol v1) playing a scripted 3-D mouse.",
               "teleop_spacenavd_emulator"};
  std::string socket = "/tmp/teleop_spnav.sock", script;
  double wait_client_s = 30.0;
  int repeat_ms = 0;
  app.add_option("--socket", socket, "socket path to listen on (libspnav finds it through SPNAV_SOCKET)")
      ->capture_default_str();
  app.add_option("--script", script,
                 "motion script: lines '<t_s> motion x y z rx ry rz | press N | release N | "
                 "remove | add | drop | end', t from the first client's connection")
      ->check(CLI::ExistingFile);
  app.add_option("--wait-client", wait_client_s, "seconds to wait for the first client (exit 4 if none)")
      ->capture_default_str();
  app.add_option("--repeat-ms", repeat_ms, "resend the last motion this often while it is not zero (0: only on change)")
      ->capture_default_str();
  app.footer(
      "Example:\n"
      "  teleop_spacenavd_emulator --socket /tmp/spnav.sock --script tests/integration/input/data/push_x.spnav &\n"
      "  teleop_leader --config sim/scenarios/spatial_rtsbt.yaml --input spacemouse --input-device /tmp/spnav.sock\n"
      "Exit codes: 0 the script's end action or SIGINT/SIGTERM (it keeps serving after the last line),\n"
      "  1 error, 2 bad command line or script, 4 no client.");
  CLI11_PARSE(app, argc, argv);
  std::vector<Step> steps;
  try {
    if (!script.empty()) steps = load_script(script);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_spacenavd_emulator: %s\n", e.what());
    return 2;
  }
  teleop::runtime::install_shutdown_handlers();
  try {
    teleop::input::SpacenavdEmulator emu(socket);
    std::printf("teleop_spacenavd_emulator: listening on %s\n", socket.c_str());
    std::fflush(stdout);
    using clock = std::chrono::steady_clock;
    const auto give_up = clock::now() + std::chrono::duration<double>(wait_client_s);
    while (emu.clients() == 0 && !teleop::runtime::shutdown_requested()) {
      if (clock::now() > give_up) {
        std::fprintf(stderr, "teleop_spacenavd_emulator: no client within %.1f s\n", wait_client_s);
        return 4;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto t0 = clock::now();
    std::array<int, 6> last{};
    auto last_sent = clock::now();
    std::size_t next = 0;
    while (!teleop::runtime::shutdown_requested()) {
      const double t = std::chrono::duration<double>(clock::now() - t0).count();
      for (; next < steps.size() && steps[next].at_s <= t; ++next) {
        const Step& s = steps[next];
        if (s.what == "motion")
          emu.motion(s.v), last = s.v, last_sent = clock::now();
        else if (s.what == "press")
          emu.button(s.button, true);
        else if (s.what == "release")
          emu.button(s.button, false);
        else if (s.what == "remove")
          emu.device(false);
        else if (s.what == "add")
          emu.device(true);
        else if (s.what == "drop")
          emu.drop_clients();
        else if (s.what == "end")
          return 0;
      }
      if (repeat_ms > 0 && last != std::array<int, 6>{} &&
          clock::now() - last_sent >= std::chrono::milliseconds(repeat_ms)) {
        emu.motion(last);
        last_sent = clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_spacenavd_emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
