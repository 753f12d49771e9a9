/* Wire frames: COBS(payload || CRC-16/CCITT-FALSE big-endian) followed by one 0x00.
 * See docs/protocol.md. A receiver assembles bytes up to the delimiter with a bounded
 * buffer; overlong input is dropped up to the next delimiter. */
#ifndef BT_FRAME_H
#define BT_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bt/cobs.h"

#define BT_FRAME_MAX_PAYLOAD 1000u
#define BT_FRAME_MAX_WIRE (BT_COBS_MAX_ENCODED(BT_FRAME_MAX_PAYLOAD + 2u) + 1u)

typedef enum {
    BT_FRAME_OK = 0,
    BT_FRAME_ERR_COBS = -1,   /* not a valid COBS block */
    BT_FRAME_ERR_SHORT = -2,  /* fewer than the two CRC bytes */
    BT_FRAME_ERR_CRC = -3,    /* CRC mismatch */
    BT_FRAME_ERR_LONG = -4,   /* payload larger than BT_FRAME_MAX_PAYLOAD or the buffer */
} bt_frame_status;

/* Encode a payload into wire bytes ending with the 0x00 delimiter. Returns the wire
 * length, or 0 if the payload is too long or out is too small. */
size_t bt_frame_encode(const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

/* Decode one frame's bytes (without the delimiter) into payload. */
bt_frame_status bt_frame_decode(const uint8_t *wire, size_t len, uint8_t *payload, size_t cap,
                                size_t *payload_len);

/* Byte-wise receiver. */
typedef struct {
    uint8_t buf[BT_FRAME_MAX_WIRE];
    size_t len;
    bool overflow; /* the frame being received did not fit; it is reported, not decoded */
    bool ready;    /* the last push closed a frame */
} bt_frame_rx;

void bt_frame_rx_init(bt_frame_rx *rx);

/* Feed one byte. Returns true when a delimiter closes a non-empty frame: its bytes are
 * rx->buf[0 .. rx->len) until the next call. An overflowed frame closes with
 * rx->overflow set. Empty frames (two delimiters in a row) are skipped. */
bool bt_frame_rx_push(bt_frame_rx *rx, uint8_t byte);

#endif
