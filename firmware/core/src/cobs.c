/* COBS encoder and decoder; every loop is bounded by the input length. */
#include "bt/cobs.h"

size_t bt_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap)
{
    if (cap < BT_COBS_MAX_ENCODED(len)) {
        return 0;
    }
    size_t code_at = 0;
    size_t w = 1;
    uint8_t code = 1;
    for (size_t r = 0; r < len; r++) {
        if (in[r] == 0) {
            out[code_at] = code;
            code_at = w++;
            code = 1;
        } else {
            out[w++] = in[r];
            code++;
            if (code == 0xFF && r + 1u < len) {
                out[code_at] = code;
                code_at = w++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    return w;
}

int bt_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len)
{
    size_t r = 0;
    size_t w = 0;
    while (r < len) {
        uint8_t code = in[r++];
        if (code == 0 || r + (size_t)(code - 1) > len) {
            return -1;
        }
        for (uint8_t i = 1; i < code; i++) {
            if (in[r] == 0 || w >= cap) {
                return -1;
            }
            out[w++] = in[r++];
        }
        if (code != 0xFF && r < len) {
            if (w >= cap) {
                return -1;
            }
            out[w++] = 0;
        }
    }
    *out_len = w;
    return 0;
}
