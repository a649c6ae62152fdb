/* Pneumatic-unit wire protocol (see bridge/PROTOCOL.md): message layouts, encoding to
 * COBS frames and a streaming deframer. Plain C99, no allocation, so the AVR firmware and
 * the host library compile this very file and are checked against the same test vectors. */
#ifndef TPU_PROTOCOL_H
#define TPU_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#include "tpu_cobs.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TPU_PROTOCOL_VERSION 1u
#define TPU_MAX_SEGMENTS 6u /* 12 PWM channels: OCnA/B/C of the Mega's timers 1, 3, 4, 5 */
#define TPU_HEADER_BYTES 4u /* version, type, seq (u16 LE) */
#define TPU_CRC_BYTES 2u
#define TPU_MAX_BODY 64u
#define TPU_MAX_RAW (TPU_HEADER_BYTES + TPU_MAX_BODY + TPU_CRC_BYTES)
#define TPU_MAX_WIRE (TPU_COBS_MAX_ENCODED(TPU_MAX_RAW) + 1u) /* + 0x00 delimiter */
#define TPU_DUTY_FULL 10000                                   /* duties in units of 1e-4 (0.01 %) */

typedef enum {
  /* host -> board */
  TPU_SET_DUTIES = 0x01,
  TPU_CONFIGURE = 0x02,
  TPU_HEARTBEAT = 0x03,
  TPU_VENT_ALL = 0x04,
  TPU_CLEAR_FAULT = 0x05,
  TPU_GET_HELLO = 0x06,
  /* board -> host */
  TPU_HELLO = 0x81,
  TPU_ACK = 0x82,
  TPU_NACK = 0x83,
  TPU_TELEMETRY = 0x84
} tpu_type;

/* Fault bits, latched on the board until CLEAR_FAULT. */
enum {
  TPU_FAULT_HOST_SILENT = 0x0001,    /* no valid frame within the watchdog timeout */
  TPU_FAULT_OVER_PRESSURE = 0x0002,  /* a compartment exceeded the pressure limit */
  TPU_FAULT_WDT_RESET = 0x0004,      /* the AVR hardware watchdog reset the board */
  TPU_FAULT_VENT_COMMANDED = 0x0008, /* the host sent VENT_ALL */
  TPU_FAULT_BROWN_OUT = 0x0010       /* brown-out reset */
};

/* Reset cause in HELLO: the AVR MCUSR bits. */
enum {
  TPU_RESET_POWER_ON = 0x01,
  TPU_RESET_EXTERNAL = 0x02, /* includes the DTR auto-reset when the port is opened */
  TPU_RESET_BROWN_OUT = 0x04,
  TPU_RESET_WATCHDOG = 0x08,
  TPU_RESET_JTAG = 0x10
};

typedef enum {
  TPU_NACK_BAD_VERSION = 1,
  TPU_NACK_UNKNOWN_TYPE = 2,
  TPU_NACK_BAD_LENGTH = 3,
  TPU_NACK_BAD_VALUE = 4,
  TPU_NACK_FAULT_LATCHED = 5
} tpu_nack_reason;

typedef enum {
  TPU_OK = 0,
  TPU_ERR_SHORT = -1,    /* frame shorter than header + CRC */
  TPU_ERR_CRC = -2,      /* CRC mismatch */
  TPU_ERR_COBS = -3,     /* malformed COBS */
  TPU_ERR_OVERFLOW = -4, /* more bytes than TPU_MAX_WIRE before a delimiter */
  TPU_ERR_VERSION = -5,  /* version byte is not TPU_PROTOCOL_VERSION */
  TPU_ERR_TYPE = -6,     /* unknown message type */
  TPU_ERR_LENGTH = -7,   /* body length does not match the type */
  TPU_ERR_VALUE = -8,    /* a field is out of its range */
  TPU_ERR_CAPACITY = -9  /* output buffer too small */
} tpu_status;

typedef struct {
  uint8_t count;                  /* segments, 1..TPU_MAX_SEGMENTS */
  int16_t duty[TPU_MAX_SEGMENTS]; /* signed: > 0 compartment A, < 0 compartment B */
} tpu_set_duties;

typedef struct {
  uint16_t pwm_hz;         /* 31..2000 */
  uint16_t watchdog_ms;    /* host-silence timeout, 20..2000 */
  uint16_t pressure_limit; /* 0.1 kPa units; over it the board vents and latches */
  uint16_t duty_limit;     /* 0..TPU_DUTY_FULL, clamp on |duty| */
  uint16_t duty_slew;      /* max |duty| change per 10 ms, 1..TPU_DUTY_FULL */
  uint8_t segments;        /* active segments, 1..TPU_MAX_SEGMENTS */
} tpu_configure;

typedef struct {
  uint8_t protocol_version;
  uint8_t fw_major, fw_minor, fw_patch;
  uint8_t reset_cause; /* TPU_RESET_* bits */
  uint8_t max_segments;
  uint16_t fault_bits;
} tpu_hello;

typedef struct {
  uint16_t seq;   /* sequence number of the frame acknowledged */
  uint8_t type;   /* its type */
  uint8_t reason; /* NACK only: tpu_nack_reason */
} tpu_ack;

typedef struct {
  uint32_t board_ms;
  uint16_t last_applied_seq; /* seq of the SET_DUTIES the duties come from */
  uint16_t fault_bits;
  uint16_t crc_errors;   /* frames the board dropped for a bad CRC (wrapping) */
  uint16_t frame_errors; /* COBS/overflow/short frames the board dropped (wrapping) */
  uint8_t count;
  int16_t duty[TPU_MAX_SEGMENTS];          /* applied (clamped, rate limited) */
  uint16_t pressure[2 * TPU_MAX_SEGMENTS]; /* 0.1 kPa; [2i] compartment A, [2i+1] B */
} tpu_telemetry;

typedef struct {
  uint8_t version;
  uint8_t type;
  uint16_t seq;
  union {
    tpu_set_duties set_duties;
    tpu_configure configure;
    tpu_hello hello;
    tpu_ack ack; /* ACK and NACK */
    tpu_telemetry telemetry;
  } body;
} tpu_message;

/* Encodes m (version taken from m->version) into a complete wire frame, delimiter
 * included. Returns the number of bytes, or 0 if m is invalid or cap too small. */
size_t tpu_encode(const tpu_message* m, uint8_t* wire, size_t cap);

/* Parses a decoded frame (header + body, CRC already checked and stripped). */
tpu_status tpu_parse(const uint8_t* raw, size_t len, tpu_message* m);

typedef struct {
  uint8_t wire[TPU_MAX_WIRE];
  uint8_t raw[TPU_MAX_RAW];
  uint16_t wire_len;
  uint16_t raw_len;   /* valid after tpu_deframer_push returned 1 */
  uint8_t discarding; /* overflowed: drop bytes until the next delimiter */
  uint32_t frames_ok;
  uint32_t crc_errors;
  uint32_t cobs_errors;
  uint32_t overflow_errors;
  uint32_t short_errors;
} tpu_deframer;

void tpu_deframer_init(tpu_deframer* d);

/* Feeds one byte. Returns 1 when a frame with a valid CRC is in d->raw[0..d->raw_len)
 * (header + body), 0 while no frame is complete, or a negative tpu_status when a frame
 * was dropped (counted in the matching counter). Empty frames (0x00 0x00) are ignored. */
int tpu_deframer_push(tpu_deframer* d, uint8_t byte);

#ifdef __cplusplus
}
#endif

#endif
