#include "teleop/emulators/fault_schedule.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "board.h"

namespace teleop::emulators {

const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::kBoardReset:
      return "board_reset";
    case FaultKind::kValveStuck:
      return "valve_stuck";
    case FaultKind::kSerialCorrupt:
      return "serial_corrupt";
    case FaultKind::kMocapDrop:
      return "mocap_drop";
    case FaultKind::kMarkerSwap:
      return "marker_swap";
    case FaultKind::kNatNetVersion:
      return "natnet_version";
  }
  return "?";
}

const char* fault_help() noexcept {
  return "inject a rig fault at T_S seconds after the host's first valid frame (its CONFIGURE after the\n"
         "board's HELLO; --fault-clock start: after the emulator's start); repeatable. KIND[:ARG]:\n"
         "  board_reset[:watchdog|brown_out|external|power_on]  the board reboots: outputs vented, silent for\n"
         "      --boot-delay-ms, then HELLO with that reset cause (default watchdog, which the firmware latches)\n"
         "  valve_stuck[:SEG[:a|b]]  that valve keeps its duty at T and ignores commands (default segment 0,\n"
         "      the compartment driven at T)\n"
         "  serial_corrupt:P  from T on one bit of each serial byte, both directions, flips with probability P\n"
         "      (seeded: --fault-seed)\n"
         "  mocap_drop:D  no NatNet frames for D seconds\n"
         "  marker_swap[:I,J]  labelled markers I and J (frame order: base backbone, base lateral, segment 1\n"
         "      backbone, ...) exchange ids from T on (default 6,7: the tip cluster of a 3-segment rig)\n"
         "  natnet_version:M.m  the server streams and announces NatNet M.m from T on (3.0, 3.1, 4.0, 4.1)\n"
         "e.g. --fault board_reset@6 --fault serial_corrupt@4:1e-3 --fault mocap_drop@5:0.3";
}

namespace {

bool to_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

bool to_int(std::string_view s, int& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

std::optional<Fault> parse_fault(std::string_view text, std::string& error) {
  auto fail = [&](const std::string& why) -> std::optional<Fault> {
    error = "--fault '" + std::string(text) + "': " + why;
    return std::nullopt;
  };
  const auto at = text.find('@');
  if (at == std::string_view::npos) return fail("expected KIND@T_S[:ARG], e.g. board_reset@6");
  const std::string_view kind = text.substr(0, at);
  std::string_view rest = text.substr(at + 1);
  std::string_view arg;
  const auto colon = rest.find(':');
  const bool has_arg = colon != std::string_view::npos;
  if (has_arg) {
    arg = rest.substr(colon + 1);
    rest = rest.substr(0, colon);
  }
  Fault f;
  if (!to_double(rest, f.at_s) || f.at_s < 0)
    return fail("T_S must be a number of seconds >= 0, got '" + std::string(rest) + "'");
  if (kind == "board_reset") {
    f.kind = FaultKind::kBoardReset;
    f.reset_cause = TPU_RESET_WATCHDOG;
    if (has_arg) {
      if (arg == "watchdog")
        f.reset_cause = TPU_RESET_WATCHDOG;
      else if (arg == "brown_out")
        f.reset_cause = TPU_RESET_BROWN_OUT;
      else if (arg == "external")
        f.reset_cause = TPU_RESET_EXTERNAL;
      else if (arg == "power_on")
        f.reset_cause = TPU_RESET_POWER_ON;
      else
        return fail("reset cause must be watchdog, brown_out, external or power_on, got '" + std::string(arg) + "'");
    }
  } else if (kind == "valve_stuck") {
    f.kind = FaultKind::kValveStuck;
    if (has_arg) {
      std::string_view seg = arg, comp;
      const auto c2 = arg.find(':');
      if (c2 != std::string_view::npos) {
        seg = arg.substr(0, c2);
        comp = arg.substr(c2 + 1);
        if (comp == "a")
          f.compartment = 0;
        else if (comp == "b")
          f.compartment = 1;
        else
          return fail("compartment must be a or b, got '" + std::string(comp) + "'");
      }
      if (!to_int(seg, f.segment) || f.segment < 0 || f.segment >= static_cast<int>(TPU_MAX_SEGMENTS))
        return fail("segment must be an integer in 0.." + std::to_string(TPU_MAX_SEGMENTS - 1) + ", got '" +
                    std::string(seg) + "'");
    }
  } else if (kind == "serial_corrupt") {
    f.kind = FaultKind::kSerialCorrupt;
    if (!has_arg) return fail("needs the per-byte probability, e.g. serial_corrupt@4:1e-3");
    if (!to_double(arg, f.probability) || !(f.probability > 0 && f.probability <= 1))
      return fail("probability must be in (0, 1], got '" + std::string(arg) + "'");
  } else if (kind == "mocap_drop") {
    f.kind = FaultKind::kMocapDrop;
    if (!has_arg) return fail("needs the duration in seconds, e.g. mocap_drop@5:0.3");
    if (!to_double(arg, f.duration_s) || !(f.duration_s > 0))
      return fail("duration must be a number of seconds > 0, got '" + std::string(arg) + "'");
  } else if (kind == "marker_swap") {
    f.kind = FaultKind::kMarkerSwap;
    if (has_arg) {
      const auto comma = arg.find(',');
      if (comma == std::string_view::npos || !to_int(arg.substr(0, comma), f.marker_a) ||
          !to_int(arg.substr(comma + 1), f.marker_b) || f.marker_a < 0 || f.marker_b < 0 || f.marker_a == f.marker_b)
        return fail("expected two different marker indices I,J >= 0, got '" + std::string(arg) + "'");
    }
  } else if (kind == "natnet_version") {
    f.kind = FaultKind::kNatNetVersion;
    if (!has_arg) return fail("needs the version, e.g. natnet_version@5:3.1");
    try {
      f.version = bridge::natnet::parse_supported_version(arg, "version");
    } catch (const std::invalid_argument& e) {
      return fail(e.what());
    }
  } else {
    return fail("unknown kind '" + std::string(kind) +
                "' (board_reset, valve_stuck, serial_corrupt, mocap_drop, marker_swap, natnet_version)");
  }
  return f;
}

FaultSchedule::FaultSchedule(std::vector<Fault> faults) : faults_(std::move(faults)) {
  std::stable_sort(faults_.begin(), faults_.end(), [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
}

std::span<const Fault> FaultSchedule::due(double t_s) noexcept {
  const std::size_t from = next_;
  while (next_ < faults_.size() && faults_[next_].at_s <= t_s) ++next_;
  return std::span<const Fault>(faults_).subspan(from, next_ - from);
}

void ByteCorruptor::arm(double probability, std::uint64_t seed) noexcept {
  state_ = seed;
  const double p = std::clamp(probability, 0.0, 1.0);
  // p * 2^64, saturated: p = 1 flips every byte.
  threshold_ = p >= 1.0 ? UINT64_MAX : static_cast<std::uint64_t>(std::ldexp(p, 64));
}

std::uint64_t ByteCorruptor::next() noexcept {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint32_t ByteCorruptor::apply(std::span<std::uint8_t> bytes) noexcept {
  if (threshold_ == 0) return 0;
  std::uint32_t n = 0;
  for (auto& b : bytes) {
    ++seen_;
    const std::uint64_t r = next();
    if (r < threshold_ || threshold_ == UINT64_MAX) {
      b = static_cast<std::uint8_t>(b ^ (1u << (next() & 7u)));
      ++n;
    }
  }
  flipped_ += n;
  return n;
}

}  // namespace teleop::emulators
