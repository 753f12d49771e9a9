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

/* Ops: values >= 0 append record n; -1 erases. Runs until the power dies; an append the
 * memory refuses (EIO) is simply not committed. */
static void run_ops(const int *ops, size_t n_ops, model *mo)
{
    bt_log log;
    memset(mo, 0, sizeof *mo);
    if (bt_log_mount(&log, &sim.port) != BT_LOG_OK) {
        return;
    }
    for (size_t i = 0; i < n_ops && !sim.dead; i++) {
        if (ops[i] < 0) {
            memcpy(mo->before_erase, mo->committed, sizeof mo->committed);
            mo->before_count = mo->count;
            mo->inflight_kind = 2;
            if (bt_log_erase(&log) == BT_LOG_OK) {
                mo->count = 0;
            } else if (sim.dead) {
                return;
            }
        } else {
            bt_record r = make_record((uint32_t)ops[i]);
            mo->inflight = r;
            mo->inflight.epoch = log.epoch;
            mo->inflight.seq = log.count;
            mo->inflight_kind = 1;
            bt_log_status st = bt_log_append(&log, &r);
            if (st == BT_LOG_OK) {
                mo->committed[mo->count++] = r;
            } else if (sim.dead) {
                return;
            } else {
                continue; /* refused: not committed, and no longer in flight */
            }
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


/* ---- real memory faults ------------------------------------------------------------ */

static uint32_t addr_of(int copy, uint32_t slot)
{
    return (uint32_t)copy * (sim.size / 2u) + sim.page_size + slot * BT_RECORD_SIZE;
}

/* A fresh 4 KiB log (30 slots) holding records 1000 + n for n < count. */
static void fill(bt_log *log, uint32_t count)
{
    xmem_sim_init(&sim, 4096u, 128u, 11u);
    assert_int_equal(bt_log_mount(log, &sim.port), BT_LOG_OK);
    for (uint32_t n = 0; n < count; n++) {
        bt_record r = make_record(1000u + n);
        assert_int_equal(bt_log_append(log, &r), BT_LOG_OK);
    }
}

/* Record `index` reads back as make_record(id) of the log's epoch. */
static void assert_record(const bt_log *log, uint32_t index, uint32_t id)
{
    bt_record r, want = make_record(id);
    assert_int_equal(bt_log_read(log, index, &r), BT_LOG_OK);
    want.epoch = log->epoch;
    want.seq = index;
    assert_same(&r, &want);
}

static void assert_damaged(const bt_log *log, uint32_t index)
{
    bt_record r;
    assert_int_equal(bt_log_read(log, index, &r), BT_LOG_DAMAGED);
    assert_int_equal(r.seq, index);
    assert_int_equal(r.epoch, log->epoch);
    assert_true(r.status & BT_REC_DAMAGED);
}

/* Finding 1: reads of slot 3 failing once used to end the log at 3 records, and the next
 * append overwrote slot 3 ("1000 1001 1002 2000 1004 1005"). */
static void a_read_error_while_mounting_loses_nothing(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 6);
    xmem_sim_fail_reads(&sim, addr_of(0, 3), BT_RECORD_SIZE, 1);
    xmem_sim_fail_reads(&sim, addr_of(1, 3), BT_RECORD_SIZE, 1);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 6);
    bt_record r = make_record(2000);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 7);
    for (uint32_t n = 0; n < 6; n++) {
        assert_record(&log, n, 1000u + n);
    }
    assert_record(&log, 6, 2000);
    /* unreadable for good: reported damaged, never the end of the log, never overwritten */
    xmem_sim_fail_reads(&sim, addr_of(0, 3), BT_RECORD_SIZE, XMEM_FOREVER);
    xmem_sim_fail_reads(&sim, addr_of(1, 3), BT_RECORD_SIZE, XMEM_FOREVER);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 7);
    assert_int_equal(log.damaged, 1);
    assert_damaged(&log, 3);
    r = make_record(2001);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    assert_int_equal(log.slot_of[7], 7);
    xmem_sim_clear_faults(&sim);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 8);
    assert_record(&log, 3, 1003); /* readable again: nothing was lost */
    assert_record(&log, 7, 2001);
    /* a memory that does not answer at all decides nothing */
    xmem_sim_fail_reads(&sim, 0, sim.size, XMEM_FOREVER);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_EIO);
}

/* Finding 2: one bit flipped in both copies of slot 2 used to end the log there, and the
 * next append resurrected slots 3-5. */
static void a_record_damaged_in_both_copies_is_reported_and_kept(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 6);
    xmem_sim_flip(&sim, addr_of(0, 2) + 17u, 3);
    xmem_sim_flip(&sim, addr_of(1, 2) + 40u, 6);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 6);
    assert_int_equal(log.damaged, 1);
    assert_damaged(&log, 2);
    for (uint32_t n = 3; n < 6; n++) {
        assert_record(&log, n, 1000u + n);
    }
    bt_record r = make_record(2000);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    assert_int_equal(r.seq, 6);
    /* the last record damaged in both copies: reported, not silently dropped */
    xmem_sim_flip(&sim, addr_of(0, 6), 0);
    xmem_sim_flip(&sim, addr_of(1, 6) + 63u, 7);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 7);
    assert_damaged(&log, 6);
    assert_int_equal(log.next_slot, 7); /* and never written over */
    /* one copy damaged: repaired from the other */
    xmem_sim_flip(&sim, addr_of(1, 4) + 9u, 1);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.repaired, 1);
    assert_record(&log, 4, 1004);
    uint32_t crc = 0;
    assert_int_equal(bt_log_crc32(&log, &crc), BT_LOG_OK); /* placeholders included */
}

/* Finding 2: with both headers damaged the epoch used to reset to 1, current records
 * vanished and erased ones came back. */
static void the_epoch_survives_both_headers_damaged(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 5);
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    uint32_t epoch = log.epoch;
    for (uint32_t n = 0; n < 3; n++) {
        bt_record r = make_record(3000u + n);
        assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    }
    for (int copy = 0; copy < 2; copy++) {
        xmem_sim_flip(&sim, (uint32_t)copy * (sim.size / 2u) + 13u, 2); /* the epoch field */
    }
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.epoch, epoch);
    assert_int_equal(log.count, 3);
    for (uint32_t n = 0; n < 3; n++) {
        assert_record(&log, n, 3000u + n);
    }
    /* just after an erase there is no record of the new epoch: the marker tells */
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    for (int copy = 0; copy < 2; copy++) {
        xmem_sim_flip(&sim, (uint32_t)copy * (sim.size / 2u), 0); /* the magic */
    }
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.epoch, epoch + 1u);
    assert_int_equal(log.count, 0);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.repaired, 0); /* the headers were rewritten */
}

/* Both copies of every record are intact in the memory (unless the log said otherwise). */
static void assert_two_copies(const bt_log *log)
{
    for (uint32_t k = 0; k < log->count; k++) {
        uint16_t s = log->slot_of[k];
        assert_true(s != BT_LOG_NO_SLOT);
        bt_record a, b;
        assert_int_equal(bt_record_decode(sim.data + addr_of(0, s), &a), 0);
        assert_int_equal(bt_record_decode(sim.data + addr_of(1, s), &b), 0);
        assert_int_equal(a.seq, k);
        assert_memory_equal(sim.data + addr_of(0, s), sim.data + addr_of(1, s), BT_RECORD_SIZE);
    }
}

/* An erase whose marker write to copy A of slot 0 fails (a stuck bit in its time field),
 * over a copy B that was bad already, leaves a torn marker that carries the new epoch;
 * committed by the headers, the erase must leave an empty log, not one damaged record
 * (found by fuzz_log_mount). */
static void torn_erase_marker_is_no_damaged_record(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 3);
    xmem_sim_stick(&sim, addr_of(0, 0) + 9u, 2, true); /* the marker's time is 0 there */
    xmem_sim_flip(&sim, addr_of(1, 0) + 12u, 3); /* and copy B of record 0 was bad already */
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    bt_log again;
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.epoch, log.epoch);
    assert_int_equal(again.count, 0);
    assert_int_equal(again.damaged, 0);
    bt_record r = make_record(2000);
    assert_int_equal(bt_log_append(&again, &r), BT_LOG_OK);
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.count, 1);
    assert_record(&again, 0, 2000);
}

/* A slot that fails write-verify is skipped, and the record goes to the next one. Without
 * the read-back, a stuck bit or a write that did not take would leave one good copy. */
static void write_verify_retires_bad_slots(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 3);
    /* record 1003 has bit 4 of byte 20 (toolface) set: a cell stuck at 0 there */
    xmem_sim_stick(&sim, addr_of(0, 3) + 20u, 4, false);
    bt_record r = make_record(1003);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    xmem_sim_drop_after(&sim, 1); /* the next write reports success and does nothing */
    bt_record r2 = make_record(1004);
    assert_int_equal(bt_log_append(&log, &r2), BT_LOG_OK);
    assert_true(log.retired >= 2);
    assert_int_equal(log.count, 5);
    assert_int_equal(log.single, 0);
    assert_two_copies(&log);
    bt_log again;
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.count, 5);
    assert_int_equal(again.damaged, 0);
    for (uint32_t n = 0; n < 5; n++) {
        assert_record(&again, n, 1000u + n);
    }
    /* a second copy that cannot be written: the record is written again further on */
    xmem_sim_stick(&sim, addr_of(1, again.next_slot) + 5u, 0, true); /* unseen when blank */
    bt_record r3 = make_record(1005);
    assert_int_equal(bt_log_append(&again, &r3), BT_LOG_OK);
    assert_int_equal(again.single, 1);
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.count, 6);
    assert_record(&again, 5, 1005);
    /* a worn-out memory: every append is committed with two copies or refused */
    xmem_sim_clear_faults(&sim);
    xmem_sim_wear_limit(&sim, 1);
    uint32_t taken = again.count;
    for (uint32_t n = 0; n < 8; n++) {
        bt_record w = make_record(1100u + n);
        bt_log_status st = bt_log_append(&again, &w);
        assert_true(st == BT_LOG_OK || st == BT_LOG_EIO || st == BT_LOG_FULL);
        taken += st == BT_LOG_OK;
    }
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, taken); /* nothing uncommitted appears, nothing is lost */
    assert_int_equal(log.damaged, 0);
}

/* A valid copy of an earlier record in the wrong slot (a misdirected write) is not a
 * record there: the slot-index rule. */
static void a_misplaced_copy_is_not_a_record(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 5);
    memcpy(sim.data + addr_of(0, 9), sim.data + addr_of(0, 1), BT_RECORD_SIZE);
    memcpy(sim.data + addr_of(1, 9), sim.data + addr_of(1, 1), BT_RECORD_SIZE);
    memcpy(sim.data + addr_of(0, 6), sim.data + addr_of(0, 12), BT_RECORD_SIZE); /* blank */
    bt_record late = make_record(77);
    late.epoch = log.epoch;
    late.seq = 20; /* claims slot 20 while sitting in slot 7 */
    bt_record_encode(&late, sim.data + addr_of(0, 7));
    bt_record_encode(&late, sim.data + addr_of(1, 7));
    /* one slot too early is misplaced too: seq 8 in slot 7's copy would be a record */
    late.seq = 8;
    bt_record_encode(&late, sim.data + addr_of(0, 7));
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 5);
    assert_int_equal(log.damaged, 0);
    bt_record r;
    assert_int_equal(bt_log_read(&log, 5, &r), BT_LOG_RANGE);
}

/* ---- issue 19: the faults an outside review still lost records to ------------------- */

/* The bytes record make_record(id) has as record `seq` of `epoch`. */
static void encoded(uint32_t epoch, uint32_t seq, uint32_t id, uint8_t out[BT_RECORD_SIZE])
{
    bt_record r = make_record(id);
    r.epoch = epoch;
    r.seq = seq;
    bt_record_encode(&r, out);
}

/* A cell of `addr` stuck at the opposite of what `want` has in bit 0: a write of `want`
 * there never verifies. */
static void stick_against(uint32_t addr, const uint8_t *want)
{
    xmem_sim_stick(&sim, addr, 0, (*want & 1u) == 0u);
}

/* Append make_record(id); on OK remember (seq, id) as acknowledged. */
typedef struct {
    uint32_t seq[32], id[32], n;
} acked;

static bt_log_status append_id(bt_log *log, uint32_t id, acked *ack)
{
    bt_record r = make_record(id);
    bt_log_status st = bt_log_append(log, &r);
    if (st == BT_LOG_OK) {
        ack->seq[ack->n] = r.seq;
        ack->id[ack->n++] = id;
    }
    return st;
}

/* After a remount every acknowledged record reads back at its own seq. */
static void assert_acked(const acked *ack)
{
    bt_log log;
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    for (uint32_t i = 0; i < ack->n; i++) {
        assert_record(&log, ack->seq[i], ack->id[i]);
    }
}

/* Copy A of X lands, then reads fail for a while (or the writes report a failure that
 * took): X's append may fail, but the next record never gets X's seq (it used to, and
 * after a remount record 3 was X and the acknowledged Y was gone). */
static void a_failed_append_never_gives_its_seq_away(void **state)
{
    (void)state;
    for (int scenario = 0; scenario < 5; scenario++) {
        bt_log log;
        fill(&log, 3);
        acked ack = {{0, 1, 2}, {1000, 1001, 1002}, 3};
        if (scenario == 0) { /* copy A lands, the next 12 reads fail */
            xmem_sim_fail_reads_after(&sim, 1, 0, sim.size, 12);
        } else if (scenario == 1) { /* 4 writes report an error, the data took */
            xmem_sim_fail_writes(&sim, 1, 4, XMEM_TOOK_ALL);
        } else if (scenario == 2) { /* 4 writes report an error, a part took */
            xmem_sim_fail_writes(&sim, 1, 4, XMEM_TOOK_PART);
        } else if (scenario == 3) { /* copy A lands unseen, the other slots take nothing */
            xmem_sim_fail_reads_after(&sim, 1, addr_of(0, 3), BT_RECORD_SIZE, 6);
            xmem_sim_fail_writes(&sim, 2, 3, XMEM_TOOK_NOTHING);
        } else { /* 4 writes fail and take nothing */
            xmem_sim_fail_writes(&sim, 1, 4, XMEM_TOOK_NOTHING);
        }
        bt_log_status x = append_id(&log, 2000, &ack);
        assert_true(x == BT_LOG_OK || x == BT_LOG_EIO);
        assert_int_equal(append_id(&log, 2001, &ack), BT_LOG_OK);
        assert_record(&log, ack.seq[ack.n - 1u], 2001); /* READ shows Y ... */
        assert_acked(&ack);                               /* ... and so does a remount */
        if (scenario == 0) {
            assert_int_equal(x, BT_LOG_OK); /* read again after the tries: it was there */
            assert_int_equal(ack.seq[3], 3);
        }
        if (scenario == 4) { /* nothing of X anywhere: its seq goes to Y, nothing damaged */
            assert_int_equal(x, BT_LOG_EIO);
            assert_int_equal(ack.seq[ack.n - 1u], 3);
            assert_int_equal(log.damaged, 0);
        }
        if (scenario == 3) {
            assert_int_equal(x, BT_LOG_EIO);
            assert_int_equal(ack.seq[ack.n - 1u], 4); /* X's seq was used up */
            bt_log again;
            assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
            assert_record(&again, 3, 2000); /* copy A was durable: X is committed */
        }
    }
}

/* Copy B of slot 4 fails its read-back and the duplicate went to slot 5, on copy A's
 * page: a cut during that write took the record's only good copy (80 of 200 runs). */
static void the_duplicate_goes_to_another_page(void **state)
{
    (void)state;
    for (uint32_t seed = 0; seed < 50; seed++) {
        bt_log log;
        fill(&log, 4);
        uint8_t want[BT_RECORD_SIZE];
        encoded(log.epoch, 4, 2000, want);
        stick_against(addr_of(1, 4) + 8u, want + 8);
        sim.rng = seed;
        xmem_sim_cut_after(&sim, 3); /* copy A, copy B (fails), then the duplicate */
        bt_record r = make_record(2000);
        (void)bt_log_append(&log, &r);
        assert_true(sim.dead);
        xmem_sim_power_on(&sim);
        bt_log again;
        assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
        assert_int_equal(again.count, 5);
        assert_int_equal(again.damaged, 0);
        assert_record(&again, 4, 2000);
    }
}

/* A cut during copy A of an even slot garbles its page neighbour; that page used to be
 * refused in every later epoch, so that after 4 such cuts and an erase the first append
 * on a healthy memory returned EIO. Bad copies of unused slots are blanked instead. */
static void cuts_do_not_eat_capacity(void **state)
{
    (void)state;
    xmem_sim_init(&sim, 4096u, 128u, 21u);
    bt_log log;
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    for (uint32_t round = 0; round < 6; round++) {
        bt_record r = make_record(round);
        xmem_sim_cut_after(&sim, 1);
        (void)bt_log_append(&log, &r);
        assert_true(sim.dead);
        xmem_sim_power_on(&sim);
        assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
        assert_int_equal(log.count, 0);
    }
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    for (uint32_t n = 0; n < log.capacity; n++) {
        bt_record r = make_record(n);
        assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    }
    assert_int_equal(log.retired, 0);
    assert_true(bt_log_full(&log));
    bt_log again;
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.count, again.capacity);
    assert_int_equal(again.damaged, 0);
}

/* One misread at mount (a flipped bit in the erase marker's seq, in both copies) made a
 * permanent phantom "damaged record 0": a copy failing its CRC is read again first. */
static void one_misread_is_no_damaged_record(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 3);
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    xmem_sim_lie_reads(&sim, addr_of(0, 0) + 4u, 4, 1);
    xmem_sim_lie_reads(&sim, addr_of(1, 0) + 4u, 4, 1);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 0);
    assert_int_equal(log.damaged, 0);
    assert_int_equal(log.repaired, 0);
    for (uint32_t n = 0; n < 3; n++) {
        bt_record r = make_record(3000u + n);
        assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
        assert_int_equal(r.seq, n);
    }
    /* a record read wrongly once in both copies: neither damaged nor rewritten */
    xmem_sim_lie_reads(&sim, addr_of(0, 1) + 30u, 1, 1);
    xmem_sim_lie_reads(&sim, addr_of(1, 1) + 50u, 1, 1);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 3);
    assert_int_equal(log.damaged, 0);
    assert_int_equal(log.repaired, 0);
    assert_record(&log, 1, 3001);
}

/* Two half-bad neighbours on one page (slot 4's copy A, slot 5's copy B): repairing one
 * tears the page that holds the other's only good copy. A cut at any write of that mount
 * used to leave the other reported damaged (40 of 100). */
static void repairing_two_half_bad_neighbours_survives_a_cut(void **state)
{
    (void)state;
    for (uint32_t cut = 1; cut <= 8; cut++) {
        for (uint32_t seed = 0; seed < 10; seed++) {
            bt_log log;
            fill(&log, 6);
            xmem_sim_flip(&sim, addr_of(0, 4) + 20u, 1);
            xmem_sim_flip(&sim, addr_of(1, 5) + 33u, 6);
            sim.rng = 97u * cut + seed;
            xmem_sim_cut_after(&sim, cut);
            (void)bt_log_mount(&log, &sim.port);
            xmem_sim_power_on(&sim);
            bt_log again;
            assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
            assert_int_equal(again.count, 6);
            assert_int_equal(again.damaged, 0);
            for (uint32_t n = 0; n < 6; n++) {
                assert_record(&again, n, 1000u + n);
            }
            bt_log third;
            assert_int_equal(bt_log_mount(&third, &sim.port), BT_LOG_OK);
            assert_int_equal(third.repaired, 0);
        }
    }
}

/* A page that holds a copy nobody can read (of an unused slot) is not written: a tear of
 * it could make that slot read as a damaged record. The append skips exactly the rest of
 * that page and goes on at the next page's first slot. */
static void an_unsafe_page_is_skipped_exactly(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 4);
    xmem_sim_fail_reads(&sim, addr_of(1, 5), BT_RECORD_SIZE, XMEM_FOREVER);
    uint32_t page_a = addr_of(0, 4) / sim.page_size, page_b = addr_of(1, 4) / sim.page_size;
    uint32_t before_a = sim.page_writes[page_a], before_b = sim.page_writes[page_b];
    bt_record r = make_record(2000);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    assert_int_equal(log.slot_of[4], 6);
    assert_int_equal(log.retired, 2);
    assert_int_equal(sim.page_writes[page_a], before_a);
    assert_int_equal(sim.page_writes[page_b], before_b);
    bt_log again;
    assert_int_equal(bt_log_mount(&again, &sim.port), BT_LOG_OK);
    assert_int_equal(again.count, 5);
    assert_int_equal(again.damaged, 0);
    assert_record(&again, 4, 2000);
}

/* Both headers damaged and slot 0 too (record 0 destroyed in both copies): only the
 * records in later slots tell the epoch, and the scan must follow them (else the erased
 * records of epoch 1 came back). */
static void the_epoch_follows_the_newest_block(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 4);
    assert_int_equal(bt_log_erase(&log), BT_LOG_OK);
    uint32_t epoch = log.epoch;
    for (uint32_t n = 0; n < 3; n++) {
        bt_record r = make_record(3000u + n);
        assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK);
    }
    for (int copy = 0; copy < 2; copy++) {
        xmem_sim_flip(&sim, (uint32_t)copy * (sim.size / 2u) + 13u, 2);
        xmem_sim_fail_reads(&sim, addr_of(copy, 0), BT_RECORD_SIZE, XMEM_FOREVER);
    }
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.epoch, epoch);
    assert_int_equal(log.count, 3);
    assert_damaged(&log, 0);
    assert_record(&log, 1, 3001);
    assert_record(&log, 2, 3002);
}

/* An erase cut after its marker, before its headers: slot 0 tells the new epoch, so the
 * mount reads the memory in one pass (a second full scan would double the boot time the
 * watchdog allows), and nothing of the old epoch comes back. */
static void a_cut_erase_mounts_in_one_pass(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 20);
    xmem_sim_cut_after(&sim, 2); /* the marker's copy A is durable, header A is torn */
    (void)bt_log_erase(&log);
    xmem_sim_power_on(&sim);
    uint32_t reads = sim.reads;
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 0);
    /* headers, slot 0, one scan (2 copies a slot, a bad copy read 3 times), repairs */
    assert_true(sim.reads - reads < 2u * log.capacity + 40u);
}

/* An image the firmware before this format's rules could leave: X's copy A in slot 3 (its
 * append failed, the read-back could not tell), and Y, acknowledged with the same seq, in
 * both copies of slot 5. The copies decide, not the first slot: record 3 is Y. */
static void two_blocks_of_one_seq_are_decided_by_their_copies(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 3);
    uint8_t x[BT_RECORD_SIZE], y[BT_RECORD_SIZE];
    encoded(log.epoch, 3, 2000, x);
    encoded(log.epoch, 3, 2001, y);
    memcpy(sim.data + addr_of(0, 3), x, BT_RECORD_SIZE);
    memcpy(sim.data + addr_of(0, 5), y, BT_RECORD_SIZE);
    memcpy(sim.data + addr_of(1, 5), y, BT_RECORD_SIZE);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 4);
    assert_record(&log, 3, 2001);
    /* the same bytes twice are one record with a second home */
    memcpy(sim.data + addr_of(0, 7), y, BT_RECORD_SIZE);
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 4);
    assert_record(&log, 3, 2001);
}

/* Found by fuzz_log_mount: a block that lost its seq to a complete one, alone on the page
 * of the next append, must get no second home (its twin would then win the seq). */
static void a_block_that_lost_its_seq_gets_no_second_home(void **state)
{
    (void)state;
    bt_log log;
    fill(&log, 3);
    uint8_t x[BT_RECORD_SIZE], y[BT_RECORD_SIZE];
    encoded(log.epoch, 3, 2000, x);
    encoded(log.epoch, 3, 2001, y);
    memcpy(sim.data + addr_of(0, 3), y, BT_RECORD_SIZE);
    memcpy(sim.data + addr_of(1, 3), y, BT_RECORD_SIZE);
    memcpy(sim.data + addr_of(0, 4), x, BT_RECORD_SIZE); /* one copy: loses seq 3 */
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 4);
    assert_record(&log, 3, 2001);
    bt_record r = make_record(3000);
    assert_int_equal(bt_log_append(&log, &r), BT_LOG_OK); /* slot 5: slot 4's page */
    assert_int_equal(bt_log_mount(&log, &sim.port), BT_LOG_OK);
    assert_int_equal(log.count, 5);
    assert_record(&log, 3, 2001);
    assert_record(&log, 4, 3000);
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
        cmocka_unit_test(a_read_error_while_mounting_loses_nothing),
        cmocka_unit_test(a_record_damaged_in_both_copies_is_reported_and_kept),
        cmocka_unit_test(the_epoch_survives_both_headers_damaged),
        cmocka_unit_test(torn_erase_marker_is_no_damaged_record),
        cmocka_unit_test(write_verify_retires_bad_slots),
        cmocka_unit_test(a_misplaced_copy_is_not_a_record),
        cmocka_unit_test(a_failed_append_never_gives_its_seq_away),
        cmocka_unit_test(the_duplicate_goes_to_another_page),
        cmocka_unit_test(cuts_do_not_eat_capacity),
        cmocka_unit_test(one_misread_is_no_damaged_record),
        cmocka_unit_test(repairing_two_half_bad_neighbours_survives_a_cut),
        cmocka_unit_test(an_unsafe_page_is_skipped_exactly),
        cmocka_unit_test(the_epoch_follows_the_newest_block),
        cmocka_unit_test(a_cut_erase_mounts_in_one_pass),
        cmocka_unit_test(two_blocks_of_one_seq_are_decided_by_their_copies),
        cmocka_unit_test(a_block_that_lost_its_seq_gets_no_second_home),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
