/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor) for the
 * pneumatic-unit protocol. Plain C99 so the AVR firmware and the host share one copy.
 * Check value: "123456789" -> 0x29B1. */
#ifndef TPU_CRC16_H
#define TPU_CRC16_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TPU_CRC16_INIT 0xFFFFu

uint16_t tpu_crc16_update(uint16_t crc, const uint8_t* data, size_t len);
uint16_t tpu_crc16(const uint8_t* data, size_t len);

#ifdef __cplusplus
}
#endif

#endif
