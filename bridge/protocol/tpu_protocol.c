#include "tpu_protocol.h"

#include <string.h>

#include "tpu_crc16.h"

static void put_u16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

static void put_u32(uint8_t* p, uint32_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)((v >> 8) & 0xFFu);
  p[2] = (uint8_t)((v >> 16) & 0xFFu);
  p[3] = (uint8_t)(v >> 24);
}

static uint16_t get_u16(const uint8_t* p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

static uint32_t get_u32(const uint8_t* p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static int duty_in_range(int16_t d) { return d >= -TPU_DUTY_FULL && d <= TPU_DUTY_FULL; }

/* Writes the body of m into b; returns its length or -1 if a field is out of range. */
static int encode_body(const tpu_message* m, uint8_t* b) {
  uint8_t i;
  switch (m->type) {
    case TPU_SET_DUTIES: {
      const tpu_set_duties* s = &m->body.set_duties;
      if (s->count < 1 || s->count > TPU_MAX_SEGMENTS) return -1;
      b[0] = s->count;
      for (i = 0; i < s->count; ++i) {
        if (!duty_in_range(s->duty[i])) return -1;
        put_u16(b + 1 + 2 * i, (uint16_t)s->duty[i]);
      }
      return 1 + 2 * s->count;
    }
    case TPU_CONFIGURE: {
      const tpu_configure* c = &m->body.configure;
      put_u16(b + 0, c->pwm_hz);
      put_u16(b + 2, c->watchdog_ms);
      put_u16(b + 4, c->pressure_limit);
      put_u16(b + 6, c->duty_limit);
      put_u16(b + 8, c->duty_slew);
      b[10] = c->segments;
      return 11;
    }
    case TPU_HEARTBEAT:
    case TPU_VENT_ALL:
    case TPU_CLEAR_FAULT:
    case TPU_GET_HELLO:
      return 0;
    case TPU_HELLO: {
      const tpu_hello* h = &m->body.hello;
      b[0] = h->protocol_version;
      b[1] = h->fw_major;
      b[2] = h->fw_minor;
      b[3] = h->fw_patch;
      b[4] = h->reset_cause;
      b[5] = h->max_segments;
      put_u16(b + 6, h->fault_bits);
      return 8;
    }
    case TPU_ACK:
      put_u16(b, m->body.ack.seq);
      b[2] = m->body.ack.type;
      return 3;
    case TPU_NACK:
      put_u16(b, m->body.ack.seq);
      b[2] = m->body.ack.type;
      b[3] = m->body.ack.reason;
      return 4;
    case TPU_TELEMETRY: {
      const tpu_telemetry* t = &m->body.telemetry;
      uint8_t* p = b + 13;
      if (t->count > TPU_MAX_SEGMENTS) return -1;
      put_u32(b + 0, t->board_ms);
      put_u16(b + 4, t->last_applied_seq);
      put_u16(b + 6, t->fault_bits);
      put_u16(b + 8, t->crc_errors);
      put_u16(b + 10, t->frame_errors);
      b[12] = t->count;
      for (i = 0; i < t->count; ++i, p += 2) put_u16(p, (uint16_t)t->duty[i]);
      for (i = 0; i < 2 * t->count; ++i, p += 2) put_u16(p, t->pressure[i]);
      return (int)(p - b);
    }
    default:
      return -1;
  }
}

size_t tpu_encode(const tpu_message* m, uint8_t* wire, size_t cap) {
  uint8_t raw[TPU_MAX_RAW];
  int body;
  size_t n;
  size_t encoded;
  uint16_t crc;
  raw[0] = m->version;
  raw[1] = m->type;
  put_u16(raw + 2, m->seq);
  body = encode_body(m, raw + TPU_HEADER_BYTES);
  if (body < 0) return 0;
  n = TPU_HEADER_BYTES + (size_t)body;
  crc = tpu_crc16(raw, n);
  put_u16(raw + n, crc);
  n += TPU_CRC_BYTES;
  if (cap < 1) return 0;
  encoded = tpu_cobs_encode(raw, n, wire, cap - 1);
  if (encoded == 0) return 0;
  wire[encoded] = 0x00;
  return encoded + 1;
}

tpu_status tpu_parse(const uint8_t* raw, size_t len, tpu_message* m) {
  const uint8_t* b = raw + TPU_HEADER_BYTES;
  size_t n;
  uint8_t i;
  if (len < TPU_HEADER_BYTES) return TPU_ERR_SHORT;
  memset(m, 0, sizeof(*m));
  m->version = raw[0];
  m->type = raw[1];
  m->seq = get_u16(raw + 2);
  if (m->version != TPU_PROTOCOL_VERSION) return TPU_ERR_VERSION;
  n = len - TPU_HEADER_BYTES;
  switch (m->type) {
    case TPU_SET_DUTIES: {
      tpu_set_duties* s = &m->body.set_duties;
      if (n < 1) return TPU_ERR_LENGTH;
      s->count = b[0];
      if (s->count < 1 || s->count > TPU_MAX_SEGMENTS) return TPU_ERR_VALUE;
      if (n != 1u + 2u * s->count) return TPU_ERR_LENGTH;
      for (i = 0; i < s->count; ++i) {
        s->duty[i] = (int16_t)get_u16(b + 1 + 2 * i);
        if (!duty_in_range(s->duty[i])) return TPU_ERR_VALUE;
      }
      return TPU_OK;
    }
    case TPU_CONFIGURE: {
      tpu_configure* c = &m->body.configure;
      if (n != 11) return TPU_ERR_LENGTH;
      c->pwm_hz = get_u16(b + 0);
      c->watchdog_ms = get_u16(b + 2);
      c->pressure_limit = get_u16(b + 4);
      c->duty_limit = get_u16(b + 6);
      c->duty_slew = get_u16(b + 8);
      c->segments = b[10];
      if (c->pwm_hz < 31 || c->pwm_hz > 2000 || c->watchdog_ms < 20 || c->watchdog_ms > 2000 ||
          c->duty_limit > TPU_DUTY_FULL || c->duty_slew < 1 || c->duty_slew > TPU_DUTY_FULL || c->segments < 1 ||
          c->segments > TPU_MAX_SEGMENTS) {
        return TPU_ERR_VALUE;
      }
      return TPU_OK;
    }
    case TPU_HEARTBEAT:
    case TPU_VENT_ALL:
    case TPU_CLEAR_FAULT:
    case TPU_GET_HELLO:
      return n == 0 ? TPU_OK : TPU_ERR_LENGTH;
    case TPU_HELLO: {
      tpu_hello* h = &m->body.hello;
      if (n != 8) return TPU_ERR_LENGTH;
      h->protocol_version = b[0];
      h->fw_major = b[1];
      h->fw_minor = b[2];
      h->fw_patch = b[3];
      h->reset_cause = b[4];
      h->max_segments = b[5];
      h->fault_bits = get_u16(b + 6);
      return TPU_OK;
    }
    case TPU_ACK:
      if (n != 3) return TPU_ERR_LENGTH;
      m->body.ack.seq = get_u16(b);
      m->body.ack.type = b[2];
      return TPU_OK;
    case TPU_NACK:
      if (n != 4) return TPU_ERR_LENGTH;
      m->body.ack.seq = get_u16(b);
      m->body.ack.type = b[2];
      m->body.ack.reason = b[3];
      return TPU_OK;
    case TPU_TELEMETRY: {
      tpu_telemetry* t = &m->body.telemetry;
      const uint8_t* p = b + 13;
      if (n < 13) return TPU_ERR_LENGTH;
      t->board_ms = get_u32(b + 0);
      t->last_applied_seq = get_u16(b + 4);
      t->fault_bits = get_u16(b + 6);
      t->crc_errors = get_u16(b + 8);
      t->frame_errors = get_u16(b + 10);
      t->count = b[12];
      if (t->count > TPU_MAX_SEGMENTS) return TPU_ERR_VALUE;
      if (n != 13u + 6u * t->count) return TPU_ERR_LENGTH;
      for (i = 0; i < t->count; ++i, p += 2) t->duty[i] = (int16_t)get_u16(p);
      for (i = 0; i < 2 * t->count; ++i, p += 2) t->pressure[i] = get_u16(p);
      return TPU_OK;
    }
    default:
      return TPU_ERR_TYPE;
  }
}

void tpu_deframer_init(tpu_deframer* d) { memset(d, 0, sizeof(*d)); }

int tpu_deframer_push(tpu_deframer* d, uint8_t byte) {
  long decoded;
  uint16_t crc;
  if (byte != 0x00) {
    if (d->discarding) return 0;
    if (d->wire_len >= TPU_MAX_WIRE) {
      /* Too long to be ours: drop everything up to the next delimiter. */
      d->discarding = 1;
      d->wire_len = 0;
      ++d->overflow_errors;
      return TPU_ERR_OVERFLOW;
    }
    d->wire[d->wire_len++] = byte;
    return 0;
  }
  if (d->discarding) {
    d->discarding = 0;
    return 0;
  }
  if (d->wire_len == 0) return 0;
  decoded = tpu_cobs_decode(d->wire, d->wire_len, d->raw, sizeof(d->raw));
  d->wire_len = 0;
  if (decoded < 0) {
    ++d->cobs_errors;
    return TPU_ERR_COBS;
  }
  if (decoded < (long)(TPU_HEADER_BYTES + TPU_CRC_BYTES)) {
    ++d->short_errors;
    return TPU_ERR_SHORT;
  }
  d->raw_len = (uint16_t)(decoded - (long)TPU_CRC_BYTES);
  crc = tpu_crc16(d->raw, d->raw_len);
  if (crc != get_u16(d->raw + d->raw_len)) {
    ++d->crc_errors;
    return TPU_ERR_CRC;
  }
  ++d->frames_ok;
  return 1;
}
