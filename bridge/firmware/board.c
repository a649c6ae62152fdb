#include "board.h"

#include <string.h>

void tpu_board_default_config(tpu_configure* cfg) {
  cfg->pwm_hz = 100;
  cfg->watchdog_ms = 200;
  cfg->pressure_limit = 1450;
  cfg->duty_limit = TPU_DUTY_FULL;
  cfg->duty_slew = 1000;
  cfg->segments = 3;
}

static void send(tpu_board* b, tpu_message* m) {
  uint8_t wire[TPU_MAX_WIRE];
  size_t n;
  m->version = TPU_PROTOCOL_VERSION;
  m->seq = b->tx_seq++;
  n = tpu_encode(m, wire, sizeof(wire));
  if (n > 0 && b->write) b->write(b->write_ctx, wire, n);
}

static void send_hello(tpu_board* b) {
  tpu_message m;
  memset(&m, 0, sizeof(m));
  m.type = TPU_HELLO;
  m.body.hello.protocol_version = TPU_PROTOCOL_VERSION;
  m.body.hello.fw_major = TPU_FW_MAJOR;
  m.body.hello.fw_minor = TPU_FW_MINOR;
  m.body.hello.fw_patch = TPU_FW_PATCH;
  m.body.hello.reset_cause = b->reset_cause;
  m.body.hello.max_segments = TPU_MAX_SEGMENTS;
  m.body.hello.fault_bits = b->fault_bits;
  send(b, &m);
}

static void send_ack(tpu_board* b, uint16_t seq, uint8_t type) {
  tpu_message m;
  memset(&m, 0, sizeof(m));
  m.type = TPU_ACK;
  m.body.ack.seq = seq;
  m.body.ack.type = type;
  send(b, &m);
}

static void send_nack(tpu_board* b, uint16_t seq, uint8_t type, uint8_t reason) {
  tpu_message m;
  memset(&m, 0, sizeof(m));
  m.type = TPU_NACK;
  m.body.ack.seq = seq;
  m.body.ack.type = type;
  m.body.ack.reason = reason;
  send(b, &m);
}

static void send_telemetry(tpu_board* b, uint32_t now_ms) {
  tpu_message m;
  uint8_t i;
  memset(&m, 0, sizeof(m));
  m.type = TPU_TELEMETRY;
  m.body.telemetry.board_ms = now_ms;
  m.body.telemetry.last_applied_seq = b->last_applied_seq;
  m.body.telemetry.fault_bits = b->fault_bits;
  m.body.telemetry.crc_errors = (uint16_t)b->rx.crc_errors;
  m.body.telemetry.frame_errors = (uint16_t)(b->rx.cobs_errors + b->rx.overflow_errors + b->rx.short_errors);
  m.body.telemetry.count = b->cfg.segments;
  for (i = 0; i < b->cfg.segments; ++i) {
    m.body.telemetry.duty[i] = b->applied[i];
    m.body.telemetry.pressure[2 * i] = b->pressure[2 * i];
    m.body.telemetry.pressure[2 * i + 1] = b->pressure[2 * i + 1];
  }
  send(b, &m);
}

/* Venting is immediate, never rate limited: de-energised 3/2 valves exhaust. */
static void write_outputs(tpu_board* b) {
  uint8_t i;
  for (i = 0; i < TPU_MAX_SEGMENTS; ++i) {
    int16_t d = (i < b->cfg.segments && !b->fault_bits) ? b->applied[i] : 0;
    /* The sign selects the compartment, so only one of the pair is ever driven. */
    b->channel_duty[2 * i] = d > 0 ? (uint16_t)d : 0u;
    b->channel_duty[2 * i + 1] = d < 0 ? (uint16_t)(-d) : 0u;
  }
  b->supply_open = b->fault_bits ? 0u : 1u;
}

static void vent(tpu_board* b, uint16_t fault) {
  b->fault_bits |= fault;
  memset(b->target, 0, sizeof(b->target));
  memset(b->applied, 0, sizeof(b->applied));
  write_outputs(b);
}

void tpu_board_init(tpu_board* b, uint8_t reset_cause, uint32_t now_ms, tpu_write_fn write, void* ctx) {
  memset(b, 0, sizeof(*b));
  tpu_board_default_config(&b->cfg);
  tpu_deframer_init(&b->rx);
  b->write = write;
  b->write_ctx = ctx;
  b->reset_cause = reset_cause;
  b->last_rx_ms = now_ms;
  b->last_tick_ms = now_ms;
  /* A watchdog or brown-out reset means something went wrong: the host must acknowledge. */
  if (reset_cause & TPU_RESET_WATCHDOG) b->fault_bits |= TPU_FAULT_WDT_RESET;
  if (reset_cause & TPU_RESET_BROWN_OUT) b->fault_bits |= TPU_FAULT_BROWN_OUT;
  write_outputs(b);
  b->supply_open = 0; /* nothing commanded yet */
  send_hello(b);
}

static int16_t clamp_duty(int16_t d, uint16_t limit) {
  if (d > (int16_t)limit) return (int16_t)limit;
  if (d < -(int16_t)limit) return (int16_t)(-(int16_t)limit);
  return d;
}

static uint8_t nack_reason(tpu_status s) {
  switch (s) {
    case TPU_ERR_VERSION:
      return TPU_NACK_BAD_VERSION;
    case TPU_ERR_TYPE:
      return TPU_NACK_UNKNOWN_TYPE;
    case TPU_ERR_VALUE:
      return TPU_NACK_BAD_VALUE;
    default:
      return TPU_NACK_BAD_LENGTH;
  }
}

static void handle(tpu_board* b, const tpu_message* m, uint32_t now_ms) {
  uint8_t i;
  switch (m->type) {
    case TPU_SET_DUTIES:
      if (b->fault_bits) {
        send_nack(b, m->seq, m->type, TPU_NACK_FAULT_LATCHED);
        return;
      }
      if (m->body.set_duties.count != b->cfg.segments) {
        send_nack(b, m->seq, m->type, TPU_NACK_BAD_VALUE);
        return;
      }
      for (i = 0; i < b->cfg.segments; ++i) {
        b->target[i] = clamp_duty(m->body.set_duties.duty[i], b->cfg.duty_limit);
      }
      b->last_applied_seq = m->seq;
      return; /* acknowledged through telemetry's last_applied_seq */
    case TPU_CONFIGURE:
      if (m->body.configure.pwm_hz != b->cfg.pwm_hz) b->pwm_changed = 1;
      b->cfg = m->body.configure;
      for (i = b->cfg.segments; i < TPU_MAX_SEGMENTS; ++i) b->target[i] = b->applied[i] = 0;
      for (i = 0; i < b->cfg.segments; ++i) b->target[i] = clamp_duty(b->target[i], b->cfg.duty_limit);
      send_ack(b, m->seq, m->type);
      return;
    case TPU_HEARTBEAT:
      return;
    case TPU_VENT_ALL:
      vent(b, TPU_FAULT_VENT_COMMANDED);
      send_ack(b, m->seq, m->type);
      return;
    case TPU_CLEAR_FAULT:
      b->fault_bits = 0;
      memset(b->target, 0, sizeof(b->target));
      memset(b->applied, 0, sizeof(b->applied));
      b->last_tick_ms = now_ms;
      write_outputs(b);
      send_ack(b, m->seq, m->type);
      return;
    case TPU_GET_HELLO:
      send_hello(b);
      return;
    default:
      send_nack(b, m->seq, m->type, TPU_NACK_UNKNOWN_TYPE);
      return;
  }
}

void tpu_board_rx_byte(tpu_board* b, uint8_t byte, uint32_t now_ms) {
  tpu_message m;
  tpu_status s;
  if (tpu_deframer_push(&b->rx, byte) != 1) return;
  s = tpu_parse(b->rx.raw, b->rx.raw_len, &m);
  /* Any CRC-valid frame proves the host alive, even one we refuse. */
  b->last_rx_ms = now_ms;
  b->armed = 1;
  if (s != TPU_OK) {
    send_nack(b, m.seq, m.type, nack_reason(s));
    return;
  }
  handle(b, &m, now_ms);
}

static int16_t slew(int16_t applied, int16_t target, uint16_t step) {
  int32_t diff = (int32_t)target - (int32_t)applied;
  if (diff > (int32_t)step) diff = step;
  if (diff < -(int32_t)step) diff = -(int32_t)step;
  return (int16_t)(applied + diff);
}

void tpu_board_poll(tpu_board* b, uint32_t now_ms) {
  uint8_t i;
  if (b->armed && !(b->fault_bits & TPU_FAULT_HOST_SILENT) && (uint32_t)(now_ms - b->last_rx_ms) > b->cfg.watchdog_ms) {
    vent(b, TPU_FAULT_HOST_SILENT);
  }
  for (i = 0; i < 2 * b->cfg.segments; ++i) {
    if (b->pressure[i] > b->cfg.pressure_limit) {
      vent(b, TPU_FAULT_OVER_PRESSURE);
      break;
    }
  }
  if ((uint32_t)(now_ms - b->last_tick_ms) < TPU_BOARD_TICK_MS) return;
  /* Keep the 10 ms grid, but do not replay ticks missed during a long stall. */
  b->last_tick_ms += TPU_BOARD_TICK_MS;
  if ((uint32_t)(now_ms - b->last_tick_ms) >= TPU_BOARD_TICK_MS) b->last_tick_ms = now_ms;
  if (!b->fault_bits) {
    for (i = 0; i < b->cfg.segments; ++i) {
      b->applied[i] = slew(b->applied[i], b->target[i], b->cfg.duty_slew);
    }
  }
  write_outputs(b);
  if (!b->armed && !b->fault_bits) b->supply_open = 0;
  send_telemetry(b, now_ms);
}
