// Process exit codes of teleop_leader, teleop_follower and teleop_delay (documented in
// docs/nodes.md and in each --help). Scripts and tests branch on them.
#pragma once

namespace teleop::node {

enum ExitCode : int {
  kExitOk = 0,            // duration reached, or clean shutdown on SIGINT/SIGTERM
  kExitInternal = 1,      // unexpected error (a bug): message on stderr
  kExitUsage = 2,         // bad command line or configuration file (file, field, reason on stderr)
  kExitIncompatible = 3,  // the peer's SessionAnnounce does not match ours (mismatch named on stderr)
  kExitNoPeer = 4,        // no compatible peer (match + announce + first state) within --peer-timeout
  kExitUnavailable = 5,   // requested plant / device not available (e.g. --plant hardware)
  kExitTransport = 6,     // the DDS participant or an endpoint could not be created
  kExitDiverged = 7,      // own state or torque left the scenario's divergence bounds
  kExitOutput = 8,        // the session ran, but its log folder could not be written (disk full): named on stderr
};

}  // namespace teleop::node
