// libFuzzer target: arbitrary serial bytes into the host deframer and into the firmware's
// board logic. Besides memory safety (ASan/UBSan) it checks the board's safety invariants:
// never both compartments of a segment driven, outputs vented while a fault is latched.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "board.h"
#include "teleop/bridge/protocol.hpp"

namespace {
void sink(void*, const std::uint8_t*, std::size_t) {}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  teleop::bridge::Deframer d;
  tpu_message m;
  for (std::size_t i = 0; i < size; ++i) (void)d.push(data[i], m);

  static tpu_board b;
  tpu_board_init(&b, size ? data[0] : 0, 0, &sink, nullptr);
  std::uint32_t now = 0;
  for (std::size_t i = 0; i < size; ++i) {
    tpu_board_rx_byte(&b, data[i], now);
    if (data[i] == 0x00) {
      now += 7;  // time advances between frames: exercises slew, watchdog, telemetry
      tpu_board_poll(&b, now);
    }
    for (unsigned s = 0; s < TPU_MAX_SEGMENTS; ++s) {
      if (b.channel_duty[2 * s] > 0 && b.channel_duty[2 * s + 1] > 0) std::abort();
      if (b.channel_duty[2 * s] > TPU_DUTY_FULL || b.channel_duty[2 * s + 1] > TPU_DUTY_FULL) std::abort();
      if (b.fault_bits && (b.channel_duty[2 * s] || b.channel_duty[2 * s + 1])) std::abort();
    }
    if (b.fault_bits && b.supply_open) std::abort();
  }
  return 0;
}
