// teleop_leader: the leader node. A simulated rigid arm moved by the operator model (an
// InputDevice; a haptic device can implement the same interface), driven by the scenario's
// schedule or by a person's 3-D mouse or gamepad (--input), runs the RTSBT leader law at the
// scenario's control rate against the follower's delayed state over DDS.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "teleop/node/options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"teleop_leader: the leader node of a bilateral teleoperation session over DDS.", "teleop_leader"};
  app.footer(
      "Examples:\n"
      "  teleop_leader --config sim/scenarios/spatial_rtsbt.yaml --dds fastdds --domain 0 --log out/leader\n"
      "  teleop_leader --config sim/scenarios/spatial_rtsbt.yaml --duration 20 --fifo 80 --mlock --log out/l\n"
      "  teleop_leader --config sim/scenarios/spatial_rtsbt.yaml --input spacemouse --duration 120 --log out/l\n"
      "  teleop_leader --config sim/scenarios/spatial_rtsbt.yaml --input gamepad --input-device /dev/input/event5\n"
      "  teleop_leader --config sim/scenarios/spatial_rtsbt.yaml --input browser   # with teleop_dashboard "
      "--allow-input\n"
      "Exit codes: 0 done (or SIGINT/SIGTERM), 1 internal error, 2 bad command line or config,\n"
      "  3 incompatible peer (mismatch named), 4 no compatible peer within --peer-timeout,\n"
      "  5 device unavailable, 6 DDS failure, 7 diverged, 8 the log folder could not be written (disk full).");
  teleop::node::NodeOptions o;
  o.role = teleop::transport::Role::leader;
  teleop::node::add_node_options(app, o);
  CLI11_PARSE(app, argc, argv);
  try {
    return teleop::node::run_node(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", app.get_name().c_str(), e.what());
    return 1;
  }
}
