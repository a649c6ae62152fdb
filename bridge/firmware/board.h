/* The pneumatic unit's logic, free of AVR registers: protocol handling, host-silence
 * watchdog, fault latch, over-pressure trip, duty clamp and rate limit, one active
 * compartment per segment. main_avr.c wires it to the hardware; the host build runs the same
 * file in the unit tests and in the pneumatic-unit emulator. */
#ifndef TPU_BOARD_H
#define TPU_BOARD_H

#include <stddef.h>
#include <stdint.h>

#include "tpu_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TPU_FW_MAJOR 1u
#define TPU_FW_MINOR 0u
#define TPU_FW_PATCH 0u
#define TPU_BOARD_TICK_MS 10u /* control and telemetry period (100 Hz, the PWM period) */
#define TPU_CHANNELS (2u * TPU_MAX_SEGMENTS)

typedef void (*tpu_write_fn)(void* ctx, const uint8_t* bytes, size_t len);

typedef struct {
  /* Inputs, written by the hardware layer before tpu_board_poll. */
  uint16_t pressure[TPU_CHANNELS]; /* 0.1 kPa, [2i] compartment A of segment i, [2i+1] B */

  /* Outputs, read by the hardware layer after tpu_board_poll. */
  uint16_t channel_duty[TPU_CHANNELS]; /* valve duty 0..TPU_DUTY_FULL */
  uint8_t supply_open;                 /* 0 while a fault is latched: supply closed, vent */
  uint8_t pwm_changed;                 /* set when cfg.pwm_hz changed; hardware clears it */

  /* State. */
  tpu_configure cfg;
  int16_t target[TPU_MAX_SEGMENTS];  /* clamped command */
  int16_t applied[TPU_MAX_SEGMENTS]; /* rate-limited command in effect */
  uint16_t fault_bits;
  uint16_t last_applied_seq;
  uint16_t tx_seq;
  uint8_t reset_cause;
  uint8_t armed; /* the host-silence watchdog runs once a valid frame arrived */
  uint32_t last_rx_ms;
  uint32_t last_tick_ms;
  tpu_deframer rx;
  tpu_write_fn write;
  void* write_ctx;
} tpu_board;

/* Defaults: 100 Hz PWM, 200 ms watchdog, 145 kPa limit, full duty, full swing in 100 ms. */
void tpu_board_default_config(tpu_configure* cfg);

/* Starts the board vented and sends HELLO. reset_cause: TPU_RESET_* (MCUSR bits). */
void tpu_board_init(tpu_board* b, uint8_t reset_cause, uint32_t now_ms, tpu_write_fn write, void* ctx);

/* One received byte; complete frames are handled at once (ACK/NACK sent from here). */
void tpu_board_rx_byte(tpu_board* b, uint8_t byte, uint32_t now_ms);

/* Call at least once per millisecond: watchdog, over-pressure, 10 ms control tick, telemetry. */
void tpu_board_poll(tpu_board* b, uint32_t now_ms);

#ifdef __cplusplus
}
#endif

#endif
