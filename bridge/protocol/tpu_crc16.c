/* Bitwise CRC: a table would cost 512 bytes of AVR flash for frames of < 110 bytes. */
#include "tpu_crc16.h"

uint16_t tpu_crc16_update(uint16_t crc, const uint8_t* data, size_t len) {
  size_t i;
  for (i = 0; i < len; ++i) {
    uint8_t bit;
    crc ^= (uint16_t)((uint16_t)data[i] << 8);
    for (bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
    }
  }
  return crc;
}

uint16_t tpu_crc16(const uint8_t* data, size_t len) { return tpu_crc16_update(TPU_CRC16_INIT, data, len); }
