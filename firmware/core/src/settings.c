/* Two-copy settings store. */
#include "bt/settings.h"

#include <string.h>

#include "bt/crc.h"
#include "bt/record.h"

#define SETTINGS_MAGIC 0x53544542u /* "BETS" */
#define BODY 120u                  /* bytes covered by the CRC, which follows them */

static uint32_t slot_addr(const bt_xmem *nvm, int copy)
{
    uint32_t stride = nvm->page_size > BT_SETTINGS_SLOT ? nvm->page_size : BT_SETTINGS_SLOT;
    return (uint32_t)copy * stride;
}

static void encode(const bt_settings *s, uint32_t seq, uint8_t out[BT_SETTINGS_SLOT])
{
    memset(out, 0, BT_SETTINGS_SLOT);
    bt_put_u32(out + 0, SETTINGS_MAGIC);
    bt_put_u32(out + 4, seq);
    bt_config_encode(&s->cfg, out + 8);
    bt_put_u32(out + 104, s->serial);
    out[108] = s->armed;
    bt_put_u32(out + 112, s->base_count);
    bt_put_u32(out + 116, s->armed_at);
    bt_put_u32(out + BODY, bt_crc32(BT_CRC32_INIT, out, BODY));
}

/* Returns the sequence number of a valid copy, or 0. */
static uint32_t decode(const uint8_t in[BT_SETTINGS_SLOT], bt_settings *s)
{
    if (bt_get_u32(in) != SETTINGS_MAGIC ||
        bt_get_u32(in + BODY) != bt_crc32(BT_CRC32_INIT, in, BODY) ||
        bt_config_decode(in + 8, &s->cfg) != 0) {
        return 0;
    }
    s->serial = bt_get_u32(in + 104);
    s->armed = in[108];
    s->base_count = bt_get_u32(in + 112);
    s->armed_at = bt_get_u32(in + 116);
    return bt_get_u32(in + 4);
}

int bt_settings_load(bt_settings_store *st, const bt_xmem *nvm, bt_settings *out)
{
    st->nvm = nvm;
    st->seq = 0;
    for (int copy = 0; copy < 2; copy++) {
        uint8_t buf[BT_SETTINGS_SLOT];
        bt_settings s;
        if (nvm->read(nvm->ctx, slot_addr(nvm, copy), buf, sizeof buf) != 0) {
            continue;
        }
        uint32_t seq = decode(buf, &s);
        if (seq > st->seq) {
            st->seq = seq;
            *out = s;
        }
    }
    if (st->seq == 0) {
        memset(out, 0, sizeof *out);
        bt_config_default(&out->cfg);
        return 1;
    }
    return 0;
}

int bt_settings_save(bt_settings_store *st, const bt_settings *s)
{
    uint8_t buf[BT_SETTINGS_SLOT], check[BT_SETTINGS_SLOT];
    uint32_t seq = st->seq + 1u;
    /* copy (seq % 2) holds odd/even generations: the newest is never the one written */
    uint32_t addr = slot_addr(st->nvm, (int)(seq % 2u));
    encode(s, seq, buf);
    if (st->nvm->write(st->nvm->ctx, addr, buf, sizeof buf) != 0 ||
        st->nvm->read(st->nvm->ctx, addr, check, sizeof check) != 0 ||
        memcmp(buf, check, sizeof buf) != 0) {
        return -1;
    }
    st->seq = seq;
    return 0;
}
