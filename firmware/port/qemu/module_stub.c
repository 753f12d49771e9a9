/* The stub measurement module; see module_stub.h. */
#include "module_stub.h"

#include <string.h>

#include "bt/frame.h"
#include "bt/record.h"

void stub_power(module_stub *m, bool on)
{
    if (!on) {
        m->pending = false;
        m->tx_len = m->tx_pos = 0;
        m->rx_len = 0;
        m->rx_overflow = false;
    }
    m->powered = on;
}

static void on_frame(module_stub *m, uint32_t now_ms)
{
    uint8_t req[STUB_RX_MAX];
    size_t len = 0;
    if (!m->powered || m->rx_overflow ||
        bt_frame_decode(m->rx, m->rx_len, req, sizeof req, &len) != BT_FRAME_OK || len != 5u ||
        req[0] != 1u || req[2] != 0x41u) {
        return; /* a real module ignores what it cannot parse: the controller retries */
    }
    m->seq = req[1];
    m->averaging_s = bt_get_u16(req + 3);
    m->reply_at_ms = now_ms + (uint32_t)m->averaging_s * 1000u;
    m->pending = true;
}

void stub_receive(module_stub *m, const uint8_t *buf, size_t len, uint32_t now_ms)
{
    for (size_t i = 0; i < len; i++) {
        if (buf[i] != 0u) {
            if (m->rx_len < sizeof m->rx) {
                m->rx[m->rx_len++] = buf[i];
            } else {
                m->rx_overflow = true;
            }
            continue;
        }
        if (m->rx_len > 0u) {
            on_frame(m, now_ms);
        }
        m->rx_len = 0;
        m->rx_overflow = false;
    }
}

static bool reply_due(const module_stub *m, uint32_t now_ms)
{
    return m->pending && (int32_t)(now_ms - m->reply_at_ms) >= 0;
}

/* The reply of the host board's stub: fixed angles and raw means. */
static void build_reply(module_stub *m, uint32_t t)
{
    uint8_t reply[44] = {1, m->seq, 0xC1, 0};
    bt_put_u32(reply + 4, 123456u);             /* 12.3456 deg inclination */
    bt_put_u32(reply + 8, 2345678u);            /* 234.5678 deg azimuth */
    bt_put_u32(reply + 12, (uint32_t)-456789);  /* toolface */
    bt_put_u16(reply + 16, (uint16_t)(4000u + t % 100u));
    for (uint32_t k = 0; k < 6u; k++) {
        float v = (float)k * 100.0f + 0.25f;
        uint32_t bits;
        memcpy(&bits, &v, sizeof bits);
        bt_put_u32(reply + 18 + 4u * k, bits);
    }
    bt_put_u16(reply + 42, m->averaging_s);
    m->tx_len = bt_frame_encode(reply, sizeof reply, m->tx, sizeof m->tx);
    m->tx_pos = 0;
    m->pending = false;
}

bool stub_has_output(const module_stub *m, uint32_t now_ms)
{
    return m->tx_pos < m->tx_len || reply_due(m, now_ms);
}

size_t stub_transmit(module_stub *m, uint8_t *buf, size_t cap, uint32_t now_ms, uint32_t t)
{
    if (m->powered && reply_due(m, now_ms) && m->tx_pos >= m->tx_len) {
        build_reply(m, t);
    }
    size_t n = 0;
    while (n < cap && m->tx_pos < m->tx_len) {
        buf[n++] = m->tx[m->tx_pos++];
    }
    return n;
}
