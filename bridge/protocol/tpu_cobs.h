/* Consistent Overhead Byte Stuffing: removes every 0x00 from a frame so 0x00 can delimit
 * frames on the serial line; a receiver resynchronises at the next 0x00 after garbage. */
#ifndef TPU_COBS_H
#define TPU_COBS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Worst-case encoded size of n input bytes (no delimiter). */
#define TPU_COBS_MAX_ENCODED(n) ((n) + ((n) / 254u) + 1u)

/* Encodes in[0..n) into out; returns the encoded length, or 0 if cap is too small. */
size_t tpu_cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap);

/* Decodes in[0..n) (no delimiter) into out; returns the decoded length, or -1 if the input
 * is malformed (a zero byte or a code running past the end) or cap is too small. */
long tpu_cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap);

#ifdef __cplusplus
}
#endif

#endif
