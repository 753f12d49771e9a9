/* The record log: behaviour, capacity, and power cuts at every write step. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bt/crc.h"
#include "bt/log.h"
#include "xmem_sim.h"

static xmem_sim sim, saved;

static bt_record make_record(uint32_t n)
{
    bt_record r;
    memset(&r, 0, sizeof r);
    r.time = 1700000000u + 60u * n;
    r.inc_e4 = (int32_t)(n * 1234u % 1800000u);
    r.azi_e4 = (int32_t)(n * 98765u % 3600000u);
    r.tf_e4 = -(int32_t)n;
    r.module_temp_c100 = (int16_t)(2500 + n);
    r.borehole_temp_c100 = (int16_t)(-100 + (int)n);
    for (int k = 0; k < 6; k++) {
        r.raw[k] = (float)n * 1.5f + (float)k;
    }
    r.status = BT_REC_OK_ANGLES | BT_REC_OK_RAW;
    r.duration_s = 60;
    r.attempts = 1;
    return r;
}

static void assert_same(const bt_record *a, const bt_record *b)
{
    uint8_t x[BT_RECORD_SIZE], y[BT_RECORD_SIZE];
    bt_record_encode(a, x);
    bt_record_encode(b, y);
    assert_memory_equal(x, y, BT_RECORD_SIZE);
}

static void record_round_trip_and_crc(void **state)
{
    (void)state;
    bt_record r = make_record(7), back;
    r.epoch = 3;
    r.seq = 9;
    uint8_t raw[BT_RECORD_SIZE];
    bt_record_encode(&r, raw);
    assert_int_equal(bt_record_decode(raw, &back), 0);
    assert_same(&r, &back);
    raw[17] ^= 0x10;
    assert_int_equal(bt_record_decode(raw, &back), -1);
}

static void paper_eeprom_holds_510_records(void **state)
{
    (void)state;
    assert_int_equal(bt_log_capacity(65536u, 128u), 510u);
    assert_int_equal(bt_log_capacity(65536u, 32u), 0u); /* pages smaller than a record */
}

static void append_read_remount_and_crc(void **state)
{
    (void)state;
    const bt_xmem *mem = xmem_sim_init(&sim, 65536u, 128u, 1u);
    bt_log log;
    assert_int_equal(bt_log_mount(&log, mem), BT_LOG_OK);
    assert_int_equal(log.count, 0);
    uint32_t crc = BT_CRC32_INIT;
    for (uint32_t n = 0; n < 20; n++) {
        bt_record r = make_record(n);
        assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
        uint8_t raw[BT_RECORD_SIZE];
        bt_record_encode(&r, raw);
        crc = bt_crc32(crc, raw, sizeof raw);
    }
    bt_log again;
    assert_int_equal(bt_log_mount(&again, mem), BT_LOG_OK);
    assert_int_equal(again.count, 20);
    assert_int_equal(again.repaired, 0);
    for (uint32_t n = 0; n < 20; n++) {
        bt_record r, want = make_record(n);
        assert_int_equal(bt_log_read(&again, n, &r), BT_LOG_OK);
        want.epoch = again.epoch;
        want.seq = n;
        assert_same(&r, &want);
    }
    bt_record r;
    assert_int_equal(bt_log_read(&again, 20, &r), BT_LOG_RANGE);
    uint32_t got = 0;
    assert_int_equal(bt_log_crc32(&again, &got), BT_LOG_OK);
    assert_int_equal(got, crc);
}

static void full_log_refuses_and_erase_empties(void **state)
{
    (void)state;
    const bt_xmem *mem = xmem_sim_init(&sim, 4096u, 128u, 2u);
    bt_log log;
    assert_int_equal(bt_log_mount(&log, mem), BT_LOG_OK);
    assert_int_equal(log.capacity, 30);
    for (uint32_t n = 0; n < log.capacity; n++) {
        bt_record r = make_record(n);
        assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    }
    bt_record extra = make_record(99);
    assert_int_equal(bt_log_append(&log, &extra), BT_LOG_FULL);
    uint32_t before = sim.writes;
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    assert_int_equal(sim.writes - before, 4); /* a marker and a header per half, no wipe */
    assert_int_equal(log.count, 0);
    bt_log again;
    assert_int_equal(bt_log_mount(&again, mem), BT_LOG_OK);
    assert_int_equal(again.count, 0);
    assert_int_equal(bt_log_append(&again, &extra), BT_LOG_OK);
    assert_int_equal(bt_log_mount(&again, mem), BT_LOG_OK);
    assert_int_equal(again.count, 1);
}

/* ---- power cuts ---------------------------------------------------------------- */

typedef struct {
    bt_record committed[64];
    uint32_t count;
    bt_record inflight;
    int inflight_kind; /* 0 none, 1 append, 2 erase */
    bt_record before_erase[64]; /* an erase in flight leaves these, or nothing */
    uint32_t before_count;
} model;

/* Ops: values >= 0 append record n; -1 erases. Runs until the power dies. */
static void run_ops(const int *ops, size_t n_ops, model *mo)
{
    bt_log log;
    memset(mo, 0, sizeof *mo);
    if (bt_log_mount(&log, &sim.port) != BT_LOG_OK) {
        return;
    }
    for (size_t i = 0; i < n_ops; i++) {
        if (ops[i] < 0) {
            memcpy(mo->before_erase, mo->committed, sizeof mo->committed);
            mo->before_count = mo->count;
            mo->inflight_kind = 2;
            if (bt_log_erase(&log) != BT_LOG_OK) {
                return;
            }
            mo->count = 0;
        } else {
            bt_record r = make_record((uint32_t)ops[i]);
            mo->inflight = r;
            mo->inflight.epoch = log.epoch;
            mo->inflight.seq = log.count;
            mo->inflight_kind = 1;
            if (bt_log_append(&log, &r) != BT_LOG_OK) {
                return;
            }
            mo->committed[mo->count++] = r;
        }
        mo->inflight_kind = 0;
    }
}

static int matches(const bt_log *log, const bt_record *recs, uint32_t count)
{
    if (log->count != count) {
        return 0;
    }
    for (uint32_t k = 0; k < count; k++) {
        bt_record r;
        uint8_t x[BT_RECORD_SIZE], y[BT_RECORD_SIZE];
        if (bt_log_read(log, k, &r) != BT_LOG_OK) {
            return 0;
        }
        bt_record want = recs[k];
        want.epoch = log->epoch; /* only the epoch may differ after an erase question */
        bt_record_encode(&r, x);
        bt_record_encode(&want, y);
        if (memcmp(x, y, sizeof x) != 0) {
            return 0;
        }
    }
    return 1;
}

/* After a cut: the log is what was committed, plus at most the record in flight; an
 * erase in flight either happened or did not. Then the log must keep working. */
static void check_recovered(const model *mo)
{
    bt_log log;
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    int ok = matches(&log, mo->committed, mo->count);
    if (!ok && mo->inflight_kind == 1) {
        bt_record with[65];
        memcpy(with, mo->committed, sizeof(bt_record) * mo->count);
        with[mo->count] = mo->inflight;
        ok = matches(&log, with, mo->count + 1);
    }
    if (!ok && mo->inflight_kind == 2) {
        ok = matches(&log, mo->before_erase, mo->before_count) || log.count == 0;
    }
    assert_true(ok);
    uint32_t before = log.count;
    bt_record r = make_record(1000);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    bt_log again;
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.count, before + 1);
    assert_int_equal(again.repaired, 0);
}

static uint32_t count_writes(const int *ops, size_t n_ops, uint32_t size)
{
    xmem_sim_init(&sim, size, 128u, 5u);
    model mo;
    run_ops(ops, n_ops, &mo);
    return sim.writes;
}

static void cut_at_every_write_step(void **state)
{
    (void)state;
    const int ops[] = {0, 1, 2, 3, 4, -1, 5, 6, 7, -1, 8, 9};
    const size_t n_ops = sizeof ops / sizeof ops[0];
    uint32_t total = count_writes(ops, n_ops, 4096u);
    assert_true(total > 20);
    for (uint32_t cut = 1; cut <= total; cut++) {
        xmem_sim_init(&sim, 4096u, 128u, 1000u + cut);
        xmem_sim_cut_after(&sim, cut);
        model mo;
        run_ops(ops, n_ops, &mo);
        assert_true(sim.dead);
        xmem_sim_power_on(&sim);
        saved = sim;
        check_recovered(&mo);
        /* and cut again at every write of the recovery mount itself */
        for (uint32_t cut2 = 1; cut2 <= 4; cut2++) {
            sim = saved;
            xmem_sim_cut_after(&sim, cut2);
            bt_log log;
            (void)bt_log_mount(&log, &sim.port);
            xmem_sim_power_on(&sim);
            check_recovered(&mo);
        }
    }
}

static void random_cuts_in_long_sequences(void **state)
{
    (void)state;
    int ops[60];
    uint32_t x = 4242u;
    for (int trial = 0; trial < 150; trial++) {
        int n = 0;
        for (int i = 0; i < 60; i++) {
            x = x * 1103515245u + 12345u;
            ops[i] = ((x >> 16) % 23u == 0) ? -1 : n++;
        }
        uint32_t total = count_writes(ops, 60, 16384u); /* 126 slots: never full */
        x = x * 1103515245u + 12345u;
        uint32_t cut = 1u + (x >> 8) % total;
        xmem_sim_init(&sim, 16384u, 128u, x);
        xmem_sim_cut_after(&sim, cut);
        model mo;
        run_ops(ops, 60, &mo);
        xmem_sim_power_on(&sim);
        check_recovered(&mo);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(record_round_trip_and_crc),
        cmocka_unit_test(paper_eeprom_holds_510_records),
        cmocka_unit_test(append_read_remount_and_crc),
        cmocka_unit_test(full_log_refuses_and_erase_empties),
        cmocka_unit_test(cut_at_every_write_step),
        cmocka_unit_test(random_cuts_in_long_sequences),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
