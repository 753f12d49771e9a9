/* Frame encode/decode and the byte-wise receiver. */
#include "bt/frame.h"

#include "bt/crc.h"

size_t bt_frame_encode(const uint8_t *payload, size_t len, uint8_t *out, size_t cap)
{
    uint8_t body[BT_FRAME_MAX_PAYLOAD + 2u];
    if (len > BT_FRAME_MAX_PAYLOAD) {
        return 0;
    }
    for (size_t i = 0; i < len; i++) {
        body[i] = payload[i];
    }
    uint16_t crc = bt_crc16(BT_CRC16_INIT, payload, len);
    body[len] = (uint8_t)(crc >> 8);
    body[len + 1u] = (uint8_t)crc;
    if (cap < 1u) {
        return 0;
    }
    size_t n = bt_cobs_encode(body, len + 2u, out, cap - 1u);
    if (n == 0) {
        return 0;
    }
    out[n] = 0;
    return n + 1u;
}

bt_frame_status bt_frame_decode(const uint8_t *wire, size_t len, uint8_t *payload, size_t cap,
                                size_t *payload_len)
{
    uint8_t body[BT_FRAME_MAX_PAYLOAD + 2u];
    size_t n = 0;
    if (len > BT_COBS_MAX_ENCODED(sizeof body)) {
        return BT_FRAME_ERR_LONG;
    }
    if (bt_cobs_decode(wire, len, body, sizeof body, &n) != 0) {
        return len > BT_COBS_MAX_ENCODED(BT_FRAME_MAX_PAYLOAD + 2u) ? BT_FRAME_ERR_LONG
                                                                    : BT_FRAME_ERR_COBS;
    }
    if (n < 2u) {
        return BT_FRAME_ERR_SHORT;
    }
    size_t plen = n - 2u;
    uint16_t want = (uint16_t)(((uint16_t)body[plen] << 8) | body[plen + 1u]);
    if (bt_crc16(BT_CRC16_INIT, body, plen) != want) {
        return BT_FRAME_ERR_CRC;
    }
    if (plen > cap) {
        return BT_FRAME_ERR_LONG;
    }
    for (size_t i = 0; i < plen; i++) {
        payload[i] = body[i];
    }
    *payload_len = plen;
    return BT_FRAME_OK;
}

void bt_frame_rx_init(bt_frame_rx *rx)
{
    rx->len = 0;
    rx->overflow = false;
    rx->ready = false;
}

bool bt_frame_rx_push(bt_frame_rx *rx, uint8_t byte)
{
    if (rx->ready) {
        bt_frame_rx_init(rx);
    }
    if (byte == 0) {
        rx->ready = rx->len > 0 || rx->overflow;
        return rx->ready;
    }
    if (rx->len < sizeof rx->buf) {
        rx->buf[rx->len++] = byte;
    } else {
        rx->overflow = true;
    }
    return false;
}
