// teleop_follower: the follower node. The simulated soft arm (or, later, the pneumatic rig
// through bridge/) runs the RTSBT follower law in real time against the leader's delayed
// state; it holds when the leader is lost and resynchronises without a jump when one returns.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "teleop/node/options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"teleop_follower: the follower node of a bilateral teleoperation session over DDS.", "teleop_follower"};
  app.footer(
      "Examples:\n"
      "  teleop_follower --config sim/scenarios/spatial_rtsbt.yaml --dds cyclonedds --domain 1 --log out/follower\n"
      "  teleop_follower --config sim/scenarios/spatial_rtsbt.yaml --plant sim --hold-timeout 0.05 --log out/f\n"
      "Exit codes: 0 done (or SIGINT/SIGTERM, after holding), 1 internal error, 2 bad command line or config,\n"
      "  3 incompatible peer (mismatch named), 4 no compatible peer within --peer-timeout,\n"
      "  5 plant unavailable (--plant hardware), 6 DDS failure, 7 diverged,\n"
      "  8 the log folder could not be written (disk full).");
  teleop::node::NodeOptions o;
  o.role = teleop::transport::Role::follower;
  teleop::node::add_node_options(app, o);
  app.add_option("--plant", o.plant, "follower plant: sim (simulated soft arm) or hardware (bridge/)")
      ->check(CLI::IsMember({"sim", "hardware"}))
      ->capture_default_str();
  app.add_option("--shutdown-hold", o.shutdown_hold_s, "seconds to hold after SIGINT/SIGTERM before exiting")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return teleop::node::run_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", app.get_name().c_str(), e.what());
    return 1;
  }
}
