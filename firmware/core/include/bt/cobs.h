/* Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): removes every 0x00 from a
 * block so that 0x00 can delimit frames on the wire. Worst-case growth: 1 byte per 254. */
#ifndef BT_COBS_H
#define BT_COBS_H

#include <stddef.h>
#include <stdint.h>

/* Largest encoded size of n input bytes (without the frame delimiter). */
#define BT_COBS_MAX_ENCODED(n) ((n) + (n) / 254u + 1u)

/* Encode len bytes into out (capacity cap). Returns the encoded length, or 0 if it
 * would not fit. The output contains no 0x00. */
size_t bt_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

/* Decode len encoded bytes (no delimiter) into out. Returns the decoded length in
 * *out_len and 0, or -1 for an invalid block (a 0x00 inside, a code running past the
 * end, or output overflow). */
int bt_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len);

#endif
