/* The mirrored record log; see log.h and docs/firmware.md for the design. */
#include "bt/log.h"

#include <string.h>

#include "bt/crc.h"

#define LOG_MAGIC 0x474C5442u /* "BTLG" */
#define LOG_VERSION 1u
#define HEADER_SIZE 20u

static uint32_t half(const bt_xmem *mem)
{
    return mem->size / 2u;
}

static uint32_t slot_addr(const bt_xmem *mem, int copy, uint32_t index)
{
    return (uint32_t)copy * half(mem) + mem->page_size + index * BT_RECORD_SIZE;
}

uint32_t bt_log_capacity(uint32_t size, uint32_t page_size)
{
    if (page_size < BT_RECORD_SIZE || page_size % BT_RECORD_SIZE != 0 || size / 2u <= page_size) {
        return 0;
    }
    return (size / 2u - page_size) / BT_RECORD_SIZE;
}

static void header_encode(const bt_xmem *mem, uint32_t epoch, uint8_t out[HEADER_SIZE])
{
    bt_put_u32(out + 0, LOG_MAGIC);
    bt_put_u16(out + 4, LOG_VERSION);
    bt_put_u16(out + 6, BT_RECORD_SIZE);
    bt_put_u32(out + 8, mem->size);
    bt_put_u32(out + 12, epoch);
    bt_put_u32(out + 16, bt_crc32(BT_CRC32_INIT, out, 16));
}

/* Returns the epoch of a valid header, or 0 for a missing or torn one. */
static uint32_t header_read(const bt_xmem *mem, int copy)
{
    uint8_t buf[HEADER_SIZE];
    if (mem->read(mem->ctx, (uint32_t)copy * half(mem), buf, sizeof buf) != 0) {
        return 0;
    }
    if (bt_get_u32(buf + 16) != bt_crc32(BT_CRC32_INIT, buf, 16) ||
        bt_get_u32(buf) != LOG_MAGIC || bt_get_u16(buf + 4) != LOG_VERSION ||
        bt_get_u16(buf + 6) != BT_RECORD_SIZE || bt_get_u32(buf + 8) != mem->size) {
        return 0;
    }
    return bt_get_u32(buf + 12);
}

/* Write and read back; the only way this module changes the memory. */
static bt_log_status durable_write(const bt_xmem *mem, uint32_t addr, const uint8_t *buf,
                                   size_t len)
{
    uint8_t check[BT_RECORD_SIZE > HEADER_SIZE ? BT_RECORD_SIZE : HEADER_SIZE];
    if (mem->write(mem->ctx, addr, buf, len) != 0 || mem->read(mem->ctx, addr, check, len) != 0 ||
        memcmp(check, buf, len) != 0) {
        return BT_LOG_EIO;
    }
    return BT_LOG_OK;
}

static bt_log_status header_write(const bt_xmem *mem, int copy, uint32_t epoch)
{
    uint8_t buf[HEADER_SIZE];
    header_encode(mem, epoch, buf);
    return durable_write(mem, (uint32_t)copy * half(mem), buf, sizeof buf);
}

/* A copy is valid when its CRC holds and it belongs at this place of this epoch. */
static bool copy_valid(const bt_log *log, const uint8_t raw[BT_RECORD_SIZE], uint32_t index)
{
    bt_record rec;
    return bt_record_decode(raw, &rec) == 0 && rec.epoch == log->epoch && rec.seq == index;
}

static bool read_copy(const bt_log *log, int copy, uint32_t index, uint8_t raw[BT_RECORD_SIZE])
{
    return log->mem->read(log->mem->ctx, slot_addr(log->mem, copy, index), raw,
                          BT_RECORD_SIZE) == 0 &&
           copy_valid(log, raw, index);
}

bt_log_status bt_log_mount(bt_log *log, const bt_xmem *mem)
{
    log->mem = mem;
    log->count = 0;
    log->repaired = 0;
    log->capacity = bt_log_capacity(mem->size, mem->page_size);
    if (log->capacity == 0) {
        return BT_LOG_GEOMETRY;
    }
    uint32_t ea = header_read(mem, 0);
    uint32_t eb = header_read(mem, 1);
    /* A is always written first: if both are valid and differ, A holds the newer epoch
     * (an erase was cut between the two header writes). */
    log->epoch = ea ? ea : eb;
    if (log->epoch == 0) {
        log->epoch = 1; /* unformatted memory */
    }
    for (int copy = 0; copy < 2; copy++) {
        if ((copy == 0 ? ea : eb) != log->epoch) {
            bt_log_status st = header_write(mem, copy, log->epoch);
            if (st != BT_LOG_OK) {
                return st;
            }
            log->repaired++;
        }
    }
    for (uint32_t k = 0; k < log->capacity; k++) {
        uint8_t a[BT_RECORD_SIZE], b[BT_RECORD_SIZE];
        bool va = read_copy(log, 0, k, a);
        bool vb = read_copy(log, 1, k, b);
        if (!va && !vb) {
            break;
        }
        if (va != vb || memcmp(a, b, BT_RECORD_SIZE) != 0) {
            const uint8_t *good = va ? a : b;
            bt_log_status st = durable_write(mem, slot_addr(mem, va ? 1 : 0, k), good,
                                             BT_RECORD_SIZE);
            if (st != BT_LOG_OK) {
                return st;
            }
            log->repaired++;
        }
        log->count = k + 1u;
    }
    return BT_LOG_OK;
}

bt_log_status bt_log_append(bt_log *log, bt_record *rec)
{
    if (log->count >= log->capacity) {
        return BT_LOG_FULL;
    }
    uint8_t raw[BT_RECORD_SIZE];
    rec->epoch = log->epoch;
    rec->seq = log->count;
    bt_record_encode(rec, raw);
    for (int copy = 0; copy < 2; copy++) {
        bt_log_status st = durable_write(log->mem, slot_addr(log->mem, copy, log->count), raw,
                                         BT_RECORD_SIZE);
        if (st != BT_LOG_OK) {
            return st;
        }
    }
    log->count++;
    return BT_LOG_OK;
}

bt_log_status bt_log_read_raw(const bt_log *log, uint32_t index, uint8_t out[BT_RECORD_SIZE])
{
    if (index >= log->count) {
        return BT_LOG_RANGE;
    }
    if (read_copy(log, 0, index, out) || read_copy(log, 1, index, out)) {
        return BT_LOG_OK;
    }
    return BT_LOG_CORRUPT;
}

bt_log_status bt_log_read(const bt_log *log, uint32_t index, bt_record *rec)
{
    uint8_t raw[BT_RECORD_SIZE];
    bt_log_status st = bt_log_read_raw(log, index, raw);
    if (st == BT_LOG_OK) {
        (void)bt_record_decode(raw, rec);
    }
    return st;
}

bt_log_status bt_log_erase(bt_log *log)
{
    uint32_t next = log->epoch + 1u;
    for (int copy = 0; copy < 2; copy++) {
        bt_log_status st = header_write(log->mem, copy, next);
        if (st != BT_LOG_OK) {
            return st;
        }
        if (copy == 0) {
            log->epoch = next; /* committed: mount now finds the new epoch in A */
            log->count = 0;
        }
    }
    return BT_LOG_OK;
}

bt_log_status bt_log_crc32(const bt_log *log, uint32_t *crc)
{
    uint32_t c = BT_CRC32_INIT;
    for (uint32_t k = 0; k < log->count; k++) {
        uint8_t raw[BT_RECORD_SIZE];
        bt_log_status st = bt_log_read_raw(log, k, raw);
        if (st != BT_LOG_OK) {
            return st;
        }
        c = bt_crc32(c, raw, BT_RECORD_SIZE);
    }
    *crc = c;
    return BT_LOG_OK;
}
