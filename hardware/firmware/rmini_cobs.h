/* Consistent Overhead Byte Stuffing: frames without 0x00, so 0x00 can end a frame.
 * Part of the r_mini serial protocol reference, hardware/PROTOCOL.md. C99, no malloc. */
#ifndef RMINI_COBS_H
#define RMINI_COBS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Worst-case encoded size of n input bytes (without the 0x00 delimiter). */
#define RMINI_COBS_MAX_ENCODED(n) ((n) + (n) / 254u + 1u)

/* Encodes `len` bytes into `out` (no delimiter). Returns the encoded length (>= 1),
 * or 0 when `cap` is too small. `in` and `out` must not overlap. */
size_t rmini_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

/* Decodes `len` COBS bytes (no delimiter) into `out`; `out` may equal `in` (in place).
 * Returns 0 and sets *out_len on success, -1 on malformed input, -2 when `cap` is
 * too small. */
int rmini_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len);

#ifdef __cplusplus
}
#endif

#endif
