/* CRC-16/CCITT-FALSE, bitwise (no table: 65-byte frames do not need one). */
#include "rmini_crc16.h"

uint16_t rmini_crc16_update(uint16_t crc, uint8_t byte) {
    uint32_t c = (uint32_t)crc ^ ((uint32_t)byte << 8);
    int bit;
    for (bit = 0; bit < 8; ++bit) {
        c = (c & 0x8000u) ? ((c << 1) ^ 0x1021u) : (c << 1);
    }
    return (uint16_t)(c & 0xFFFFu);
}

uint16_t rmini_crc16(const uint8_t *data, size_t len) {
    uint16_t crc = RMINI_CRC16_INIT;
    size_t i;
    for (i = 0; i < len; ++i) {
        crc = rmini_crc16_update(crc, data[i]);
    }
    return crc;
}
