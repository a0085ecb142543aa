/* COBS encode/decode in canonical form (no empty block after a full 254-byte block at the end). */
#include "rmini_cobs.h"

size_t rmini_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap) {
    size_t code_index = 0, out_len = 1, i;
    uint8_t code = 1;
    int open = 1; /* a code byte is reserved at code_index */
    if (cap < 1) {
        return 0;
    }
    for (i = 0; i < len; ++i) {
        if (in[i] != 0) {
            if (out_len >= cap) {
                return 0;
            }
            out[out_len++] = in[i];
            ++code;
        }
        if (in[i] == 0 || code == 0xFF) {
            out[code_index] = code;
            code = 1;
            if (in[i] == 0 || i + 1 < len) {
                if (out_len >= cap) {
                    return 0;
                }
                code_index = out_len++;
                open = 1;
            } else {
                open = 0;
            }
        }
    }
    if (open) {
        out[code_index] = code;
    }
    return out_len;
}

int rmini_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len) {
    size_t index = 0, n = 0;
    while (index < len) {
        uint8_t code = in[index];
        size_t end, j;
        if (code == 0) {
            return -1;
        }
        end = index + code;
        if (end > len) {
            return -1;
        }
        for (j = index + 1; j < end; ++j) {
            if (in[j] == 0) {
                return -1;
            }
            if (n >= cap) {
                return -2;
            }
            out[n++] = in[j]; /* n <= j always, so decoding in place is safe */
        }
        index = end;
        if (code != 0xFF && index < len) {
            if (n >= cap) {
                return -2;
            }
            out[n++] = 0;
        }
    }
    *out_len = n;
    return 0;
}
