/* Two-copy settings store. */
#include "bt/settings.h"

#include <string.h>

#include "bt/crc.h"
#include "bt/record.h"

#define SETTINGS_MAGIC 0x32544542u /* "BET2": layout 2 (docs/firmware.md) */
#define BODY 120u                  /* bytes covered by the CRC, which follows them */
#define CFG_BYTES 84u              /* the configuration without its reserved tail */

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
    uint8_t cfg[BT_CONFIG_SIZE];
    bt_config_encode(&s->cfg, cfg);
    memcpy(out + 8, cfg, CFG_BYTES);
    bt_put_u32(out + 92, s->serial);
    out[96] = s->armed;
    bt_put_u32(out + 100, s->base_count);
    bt_put_u32(out + 104, s->armed_at);
    bt_put_u32(out + 108, s->module_on_s);
    bt_put_u32(out + 112, s->awake_s);
    bt_put_u32(out + BODY, bt_crc32(BT_CRC32_INIT, out, BODY));
}

/* Returns the sequence number of a valid copy, or 0. */
static uint32_t decode(const uint8_t in[BT_SETTINGS_SLOT], bt_settings *s)
{
    uint8_t cfg[BT_CONFIG_SIZE] = {0};
    memcpy(cfg, in + 8, CFG_BYTES);
    if (bt_get_u32(in) != SETTINGS_MAGIC ||
        bt_get_u32(in + BODY) != bt_crc32(BT_CRC32_INIT, in, BODY) ||
        bt_config_decode(cfg, &s->cfg) != 0) {
        return 0;
    }
    s->serial = bt_get_u32(in + 92);
    s->armed = in[96];
    s->base_count = bt_get_u32(in + 100);
    s->armed_at = bt_get_u32(in + 104);
    s->module_on_s = bt_get_u32(in + 108);
    s->awake_s = bt_get_u32(in + 112);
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
