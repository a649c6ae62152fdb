/* The firmware's protocol sources, built for the host as strict C99, against the vectors:
 * encode each vector's message and compare byte for byte, then deframe it back. */
#include <stdio.h>
#include <string.h>

#include "tpu_crc16.h"
#include "tpu_protocol.h"
#include "tpu_vectors.h"

static int failures = 0;

static void check(const char* name, const tpu_message* m, const uint8_t* want, size_t want_len) {
  uint8_t wire[TPU_MAX_WIRE];
  size_t n = tpu_encode(m, wire, sizeof(wire));
  tpu_deframer d;
  size_t i;
  int got = 0;
  if (n != want_len || memcmp(wire, want, n) != 0) {
    printf("FAIL encode %s (len %u, want %u)\n", name, (unsigned)n, (unsigned)want_len);
    ++failures;
    return;
  }
  tpu_deframer_init(&d);
  for (i = 0; i < want_len; ++i) {
    if (tpu_deframer_push(&d, want[i]) == 1) got = 1;
  }
  if (!got) {
    printf("FAIL deframe %s\n", name);
    ++failures;
  }
}

int main(void) {
  tpu_message m;
  if (tpu_crc16((const uint8_t*)"123456789", 9) != 0x29B1) {
    printf("FAIL crc check value\n");
    ++failures;
  }
  memset(&m, 0, sizeof(m));
  m.version = 1;
  m.type = TPU_SET_DUTIES;
  m.seq = 0x0102;
  m.body.set_duties.count = 3;
  m.body.set_duties.duty[0] = 2500;
  m.body.set_duties.duty[1] = -10000;
  m.body.set_duties.duty[2] = 0;
  check("set_duties_3", &m, tpu_v_set_duties_3, sizeof(tpu_v_set_duties_3));

  memset(&m, 0, sizeof(m));
  m.version = 1;
  m.type = TPU_CONFIGURE;
  m.seq = 7;
  m.body.configure.pwm_hz = 100;
  m.body.configure.watchdog_ms = 200;
  m.body.configure.pressure_limit = 1500;
  m.body.configure.duty_limit = 9000;
  m.body.configure.duty_slew = 500;
  m.body.configure.segments = 3;
  check("configure", &m, tpu_v_configure, sizeof(tpu_v_configure));

  memset(&m, 0, sizeof(m));
  m.version = 1;
  m.type = TPU_HEARTBEAT;
  m.seq = 0xFFFF;
  check("heartbeat", &m, tpu_v_heartbeat, sizeof(tpu_v_heartbeat));

  memset(&m, 0, sizeof(m));
  m.version = 1;
  m.type = TPU_HELLO;
  m.seq = 0;
  m.body.hello.protocol_version = 1;
  m.body.hello.fw_major = 1;
  m.body.hello.reset_cause = TPU_RESET_EXTERNAL;
  m.body.hello.max_segments = 6;
  check("hello", &m, tpu_v_hello, sizeof(tpu_v_hello));

  memset(&m, 0, sizeof(m));
  m.version = 1;
  m.type = TPU_TELEMETRY;
  m.seq = 300;
  m.body.telemetry.board_ms = 123456;
  m.body.telemetry.last_applied_seq = 0x0102;
  m.body.telemetry.fault_bits = TPU_FAULT_HOST_SILENT;
  m.body.telemetry.crc_errors = 3;
  m.body.telemetry.frame_errors = 4;
  m.body.telemetry.count = 2;
  m.body.telemetry.duty[0] = 2500;
  m.body.telemetry.duty[1] = -1200;
  m.body.telemetry.pressure[0] = 800;
  m.body.telemetry.pressure[3] = 650;
  check("telemetry_2", &m, tpu_v_telemetry_2, sizeof(tpu_v_telemetry_2));

  printf("%s\n", failures ? "vectors FAILED" : "vectors ok");
  return failures ? 1 : 0;
}
