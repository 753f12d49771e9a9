/* Record (de)serialisation: explicit byte order so every port writes the same bytes. */
#include "bt/record.h"

#include <string.h>

#include "bt/crc.h"

void bt_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

void bt_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

uint16_t bt_get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (uint16_t)p[1] << 8);
}

uint32_t bt_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

void bt_record_encode(const bt_record *rec, uint8_t out[BT_RECORD_SIZE])
{
    bt_put_u32(out + 0, rec->epoch);
    bt_put_u32(out + 4, rec->seq);
    bt_put_u32(out + 8, rec->time);
    bt_put_u32(out + 12, (uint32_t)rec->inc_e4);
    bt_put_u32(out + 16, (uint32_t)rec->azi_e4);
    bt_put_u32(out + 20, (uint32_t)rec->tf_e4);
    bt_put_u16(out + 24, (uint16_t)rec->module_temp_c100);
    bt_put_u16(out + 26, (uint16_t)rec->borehole_temp_c100);
    for (int k = 0; k < 6; k++) {
        uint32_t bits;
        memcpy(&bits, &rec->raw[k], sizeof bits);
        bt_put_u32(out + 28 + 4 * k, bits);
    }
    bt_put_u16(out + 52, rec->status);
    bt_put_u16(out + 54, rec->faults);
    bt_put_u16(out + 56, rec->duration_s);
    bt_put_u16(out + 58, rec->attempts);
    bt_put_u32(out + 60, bt_crc32(BT_CRC32_INIT, out, 60));
}

int bt_record_decode(const uint8_t in[BT_RECORD_SIZE], bt_record *rec)
{
    if (bt_crc32(BT_CRC32_INIT, in, 60) != bt_get_u32(in + 60)) {
        return -1;
    }
    rec->epoch = bt_get_u32(in + 0);
    rec->seq = bt_get_u32(in + 4);
    rec->time = bt_get_u32(in + 8);
    rec->inc_e4 = (int32_t)bt_get_u32(in + 12);
    rec->azi_e4 = (int32_t)bt_get_u32(in + 16);
    rec->tf_e4 = (int32_t)bt_get_u32(in + 20);
    rec->module_temp_c100 = (int16_t)bt_get_u16(in + 24);
    rec->borehole_temp_c100 = (int16_t)bt_get_u16(in + 26);
    for (int k = 0; k < 6; k++) {
        uint32_t bits = bt_get_u32(in + 28 + 4 * k);
        memcpy(&rec->raw[k], &bits, sizeof bits);
    }
    rec->status = bt_get_u16(in + 52);
    rec->faults = bt_get_u16(in + 54);
    rec->duration_s = bt_get_u16(in + 56);
    rec->attempts = bt_get_u16(in + 58);
    return 0;
}
