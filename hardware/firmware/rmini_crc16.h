/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR).
 * Part of the r_mini serial protocol reference, hardware/PROTOCOL.md. C99, no malloc. */
#ifndef RMINI_CRC16_H
#define RMINI_CRC16_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RMINI_CRC16_INIT 0xFFFFu

/* Continues `crc` over one byte. */
uint16_t rmini_crc16_update(uint16_t crc, uint8_t byte);

/* The CRC of `len` bytes; rmini_crc16("123456789", 9) == 0x29B1. */
uint16_t rmini_crc16(const uint8_t *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif
