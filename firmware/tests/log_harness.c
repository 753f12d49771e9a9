/* The record log's test runner: see log_harness.h. */
#include "log_harness.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>

#include "bt/crc.h"
#include "bt/log.h"
#include "xmem_sim.h"

const char *const h_fault_names[FC_CLASSES] = {
    "none",           "reads fail after a write", "reads lie after a write",
    "write fails but took", "write fails, part took", "dropped write",
    "stuck cell",     "wear limit",               "early flip of a committed copy",
    "one copy unreadable", "both copies unreadable", "flip in one copy",
    "flip in both copies", "both headers damaged", "transient read errors at mount",
    "lying reads at mount"};

typedef enum { S_NONE = 0, S_COMMITTED, S_USED_UP } seq_state;

/* What the memory has committed, as the harness sees it (never as the log says). */
typedef struct {
    uint32_t epoch; /* 0: not formatted yet */
    uint8_t state[BT_LOG_MAX_SLOTS];
    uint8_t raw[BT_LOG_MAX_SLOTS][BT_RECORD_SIZE];
    int destroyed; /* seq whose every copy a fault took (may read damaged), or -1 */
    bool unreadable_slot; /* a slot unreadable for good: in later epochs it may read as
                             damaged records after the last (docs/log-format.md, Limits) */
    int inflight;  /* 0, or 1 + the h_op_kind in flight */
    uint8_t inflight_raw[BT_RECORD_SIZE];
    uint8_t inflight_alt[BT_RECORD_SIZE]; /* the same as record 0 of the next epoch */
    bool has_alt, durable_alt;
    uint32_t next_epoch;
    bool durable; /* the in-flight append's copy A, or the erase's first write */
    h_fault fault;
    bool struck;   /* the early flip happened */
    bool was_cut;  /* the power was cut (an early flip strikes only before that) */
    bool failed;
    char why[256];
} model;

static xmem_sim sim;
static model mo;
static bool trace; /* H_TRACE set: every write and append on stderr (for a replay) */

static void fail(const char *fmt, ...)
{
    if (mo.failed) {
        return;
    }
    mo.failed = true;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(mo.why, sizeof mo.why, fmt, ap);
    va_end(ap);
}

static uint32_t slot_addr(int copy, uint32_t slot)
{
    return (uint32_t)copy * (sim.size / 2u) + sim.page_size + slot * BT_RECORD_SIZE;
}

static uint32_t slots(void)
{
    return bt_log_capacity(sim.size, sim.page_size);
}

static bt_record record_of(uint32_t id)
{
    bt_record r;
    memset(&r, 0, sizeof r);
    r.time = 1700000000u + 60u * id;
    r.inc_e4 = (int32_t)(id * 1234u % 1800000u);
    r.azi_e4 = (int32_t)(id * 98765u % 3600000u);
    r.tf_e4 = -(int32_t)id;
    r.module_temp_c100 = (int16_t)(2500 + id % 1000u);
    r.borehole_temp_c100 = (int16_t)(id % 3000u);
    for (int k = 0; k < 6; k++) {
        r.raw[k] = (float)id * 1.5f + (float)k;
    }
    r.status = BT_REC_OK_ANGLES | BT_REC_OK_RAW;
    r.duration_s = 60;
    r.attempts = 1;
    return r;
}

static bool header_says(int copy, uint32_t epoch)
{
    const uint8_t *h = sim.data + (uint32_t)copy * (sim.size / 2u);
    return bt_get_u32(h + 16) == bt_crc32(BT_CRC32_INIT, h, 16) &&
           bt_get_u32(h) == 0x474C5442u && bt_get_u16(h + 4) == BT_LOG_FORMAT_VERSION &&
           bt_get_u32(h + 12) == epoch;
}

/* Slots one of whose copies holds exactly `raw` (a record's homes). */
static uint32_t homes_of(const uint8_t *raw, uint32_t *out, uint32_t max)
{
    uint32_t n = 0;
    for (uint32_t s = 0; s < slots() && n < max; s++) {
        if (memcmp(sim.data + slot_addr(0, s), raw, BT_RECORD_SIZE) == 0 ||
            memcmp(sim.data + slot_addr(1, s), raw, BT_RECORD_SIZE) == 0) {
            out[n++] = s;
        }
    }
    return n;
}

/* The committed seq a fault picks (`pick` chooses among them), or -1. */
static int pick_committed(uint32_t pick)
{
    uint32_t n = 0;
    for (uint32_t k = 0; k < slots(); k++) {
        n += mo.state[k] == S_COMMITTED;
    }
    if (n == 0) {
        return -1;
    }
    uint32_t want = pick % n;
    for (uint32_t k = 0; k < slots(); k++) {
        if (mo.state[k] == S_COMMITTED && want-- == 0) {
            return (int)k;
        }
    }
    return -1;
}

/* After every write that reached the cells: did the operation in flight commit, and does
 * a fault strike now? */
static void observe(void *ctx, uint32_t addr, uint32_t len)
{
    (void)ctx;
    (void)len;
    if (trace) {
        fprintf(stderr, "  write %u at %u, %u bytes%s\n", sim.writes, addr, len,
                sim.dead ? ": power cut" : "");
    }
    if (mo.inflight == 1 + H_APPEND && !mo.durable && !mo.durable_alt && addr >= sim.page_size &&
        addr < sim.size / 2u) {
        uint32_t first = (addr - addr % sim.page_size - sim.page_size) / BT_RECORD_SIZE;
        for (uint32_t s = first; s < first + sim.page_size / BT_RECORD_SIZE && s < slots(); s++) {
            mo.durable |= memcmp(sim.data + slot_addr(0, s), mo.inflight_raw, BT_RECORD_SIZE) == 0;
            mo.durable_alt |= mo.has_alt && memcmp(sim.data + slot_addr(0, s), mo.inflight_alt,
                                                   BT_RECORD_SIZE) == 0;
        }
    }
    if (mo.inflight == 1 + H_ERASE && !mo.durable) {
        mo.durable = memcmp(sim.data + slot_addr(0, 0), mo.inflight_raw, BT_RECORD_SIZE) == 0 ||
                     header_says(0, mo.next_epoch) || header_says(1, mo.next_epoch);
    }
    mo.was_cut |= sim.dead;
    if (mo.fault.cls == FC_FLIP_EARLY && !mo.struck && sim.writes == mo.fault.at && !mo.was_cut) {
        mo.struck = true;
        int k = pick_committed(mo.fault.at);
        uint32_t home[4];
        if (k >= 0 && homes_of(mo.raw[k], home, 4) > 0) {
            xmem_sim_flip(&sim, slot_addr((int)(mo.fault.at & 1u), home[0]) + (mo.fault.at * 7u) % 64u,
                          (uint8_t)(mo.fault.at % 8u));
        }
    }
}

bool h_strikes_before(h_fault_class cls)
{
    return cls >= FC_READ_FAIL && cls <= FC_FLIP_EARLY;
}

uint32_t h_variants(h_fault_class cls, uint32_t writes)
{
    switch (cls) {
    case FC_READ_FAIL:
    case FC_READ_LIE:
    case FC_FAIL_TOOK:
    case FC_FAIL_PART:
    case FC_DROP:
    case FC_FLIP_EARLY:
        return writes; /* at = 1 .. writes */
    case FC_STUCK:
        return 64u; /* at = byte 0 .. 63 */
    default:
        return 1u;
    }
}

/* The part's own defects, present from the start or from write `at`. */
static void arm_before(const h_fault *f)
{
    uint32_t at = f->at;
    switch (f->cls) {
    case FC_READ_FAIL:
        xmem_sim_fail_reads_after(&sim, at, 0, sim.size, 12);
        break;
    case FC_READ_LIE:
        xmem_sim_lie_reads_after(&sim, at, 0, sim.size, 2);
        break;
    case FC_FAIL_TOOK:
        xmem_sim_fail_writes(&sim, at, 4, XMEM_TOOK_ALL);
        break;
    case FC_FAIL_PART:
        xmem_sim_fail_writes(&sim, at, 4, XMEM_TOOK_PART);
        break;
    case FC_DROP:
        xmem_sim_drop_after(&sim, at);
        break;
    case FC_STUCK: {
        uint32_t slot = 1u + at % 5u;
        xmem_sim_stick(&sim, slot_addr((int)((at >> 1) & 1u), slot) + at % 64u,
                       (uint8_t)((at * 3u) % 8u), ((at >> 2) & 1u) != 0);
        break;
    }
    case FC_WEAR:
        xmem_sim_wear_limit(&sim, 3u);
        break;
    default:
        break;
    }
}

/* A fault that strikes what the recovery mount left (one committed record, or the
 * headers), chosen by `pick`. */
static void strike_after(h_fault_class cls, uint32_t pick)
{
    if (cls == FC_HEADERS) {
        xmem_sim_flip(&sim, 12u + pick % 8u, 1);
        xmem_sim_flip(&sim, sim.size / 2u + pick % 16u, 5);
        return;
    }
    int k = pick_committed(pick);
    uint32_t home[8];
    uint32_t n = k < 0 ? 0 : homes_of(mo.raw[k], home, 8);
    if (n == 0) {
        return;
    }
    int copy = (int)(pick & 1u);
    uint32_t byte = 8u + pick % 52u; /* never both epoch fields: a last record so damaged
                                        reads as garbage (docs/log-format.md, Limits) */
    for (uint32_t i = 0; i < n; i++) {
        switch (cls) {
        case FC_UNREAD_ONE:
            if (i == 0) {
                xmem_sim_fail_reads(&sim, slot_addr(copy, home[i]), BT_RECORD_SIZE, XMEM_FOREVER);
            }
            break;
        case FC_FLIP_ONE:
            if (i == 0) {
                xmem_sim_flip(&sim, slot_addr(copy, home[i]) + byte, (uint8_t)(pick % 8u));
            }
            break;
        case FC_UNREAD_BOTH:
            xmem_sim_fail_reads(&sim, slot_addr(0, home[i]), BT_RECORD_SIZE, XMEM_FOREVER);
            xmem_sim_fail_reads(&sim, slot_addr(1, home[i]), BT_RECORD_SIZE, XMEM_FOREVER);
            mo.destroyed = k;
            break;
        case FC_FLIP_BOTH:
            xmem_sim_flip(&sim, slot_addr(0, home[i]) + byte, (uint8_t)(pick % 8u));
            xmem_sim_flip(&sim, slot_addr(1, home[i]) + 4u + (byte * 7u) % 60u, (uint8_t)(pick % 3u));
            mo.destroyed = k;
            break;
        case FC_MOUNT_READ:
            xmem_sim_fail_reads(&sim, slot_addr(0, home[i]), BT_RECORD_SIZE, 2);
            xmem_sim_fail_reads(&sim, slot_addr(1, home[i]), BT_RECORD_SIZE, 2);
            break;
        case FC_MOUNT_LIE:
            xmem_sim_lie_reads(&sim, slot_addr(0, home[i]) + byte, 1, 2);
            xmem_sim_lie_reads(&sim, slot_addr(1, home[i]) + byte, 1, 2);
            break;
        default:
            break;
        }
    }
}

/* A mount as the device makes it: a memory that does not answer is mounted again. */
static bt_log_status mount(bt_log *log)
{
    bt_log_status st = BT_LOG_EIO;
    for (int t = 0; t < 3 && st != BT_LOG_OK && !sim.dead; t++) {
        st = bt_log_mount(log, &sim.port);
    }
    return st;
}

/* The trailing seq numbers an append used up with nothing there are given again after a
 * mount (no block carries them): the model forgets them. */
static void forget_trailing_used(void)
{
    for (uint32_t k = slots(); k > 0 && mo.state[k - 1u] != S_COMMITTED; k--) {
        mo.state[k - 1u] = S_NONE;
    }
}

/* The log, just mounted, holds exactly what was committed. */
static void check_log(const bt_log *log, const char *when)
{
    if (mo.failed) {
        return;
    }
    if (mo.epoch == 0) {
        mo.epoch = log->epoch; /* the format itself was cut: any epoch, nothing in it */
    }
    forget_trailing_used();
    uint32_t want = 0;
    for (uint32_t k = 0; k < slots(); k++) {
        want = mo.state[k] == S_COMMITTED ? k + 1u : want;
    }
    uint32_t extra = 0; /* trailing damaged records the limit above allows */
    while (mo.unreadable_slot && log->count > want + extra && extra < 8u &&
           log->slot_of[log->count - 1u - extra] == BT_LOG_NO_SLOT) {
        extra++;
    }
    if (log->epoch != mo.epoch || log->count != want + extra) {
        fail("%s: epoch %u count %u (%u damaged), committed: epoch %u count %u", when,
             log->epoch, log->count, log->damaged, mo.epoch, want);
        return;
    }
    for (uint32_t k = 0; k < want; k++) {
        uint8_t raw[BT_RECORD_SIZE];
        bt_log_status st = BT_LOG_EIO;
        for (int t = 0; t < 5 && st == BT_LOG_EIO; t++) {
            st = bt_log_read_raw(log, k, raw); /* EIO: perhaps transient, the PC asks again */
        }
        bool same = st == BT_LOG_OK && memcmp(raw, mo.raw[k], BT_RECORD_SIZE) == 0;
        if (mo.state[k] == S_COMMITTED && !same &&
            !((int)k == mo.destroyed && (st == BT_LOG_DAMAGED || st == BT_LOG_EIO))) {
            fail("%s: committed record %u reads %s", when, k,
                 st == BT_LOG_OK ? "other bytes" : st == BT_LOG_DAMAGED ? "damaged" : "EIO");
            return;
        }
        if (mo.state[k] == S_USED_UP && st != BT_LOG_DAMAGED) {
            fail("%s: seq %u, used up by a failed append, reads %d", when, k, st);
            return;
        }
        if (mo.state[k] == S_NONE && !(mo.unreadable_slot && st == BT_LOG_DAMAGED)) {
            fail("%s: record %u was never appended", when, k);
            return;
        }
    }
}

static void run_append(bt_log *log, uint32_t id)
{
    uint32_t seq = log->count;
    if (seq < slots() && mo.state[seq] == S_COMMITTED) {
        fail("append %u: seq %u given again, its record is committed", id, seq);
        return;
    }
    bt_record r = record_of(id);
    bt_record want = r;
    want.epoch = log->epoch;
    want.seq = seq;
    bt_record_encode(&want, mo.inflight_raw);
    /* after an erase whose outcome the memory would not tell, the append mounts first:
     * then the record may be record 0 of the erase's epoch instead */
    mo.has_alt = log->remount;
    want.epoch = mo.next_epoch;
    want.seq = 0;
    bt_record_encode(&want, mo.inflight_alt);
    mo.durable = mo.durable_alt = false;
    mo.inflight = 1 + H_APPEND;
    bt_log_status st = bt_log_append(log, &r);
    mo.inflight = 0;
    if (mo.durable_alt) {
        if (mo.epoch != mo.next_epoch) {
            fail("append %u: went to epoch %u, whose erase never committed", id, mo.next_epoch);
            return;
        }
        seq = 0;
        mo.durable = true;
        memcpy(mo.inflight_raw, mo.inflight_alt, BT_RECORD_SIZE);
    }
    if (trace) {
        fprintf(stderr, "append %u as seq %u: %d, copy A durable %d; count %u, next slot %u\n",
                id, seq, st, mo.durable, log->count, log->next_slot);
    }
    if (st == BT_LOG_OK && (!mo.durable || r.seq != seq)) {
        fail("append %u: OK without a durable copy A", id);
    }
    if (seq >= slots()) {
        return;
    }
    if (mo.durable) {
        mo.state[seq] = S_COMMITTED;
        memcpy(mo.raw[seq], mo.inflight_raw, BT_RECORD_SIZE);
    } else if (log->count > seq) {
        mo.state[seq] = S_USED_UP;
    }
}

static void run_erase(bt_log *log)
{
    /* after an erase the memory would not tell, the erase mounts first: the epoch it
     * starts from is then the one the memory holds */
    mo.next_epoch = (log->remount ? mo.epoch : log->epoch) + 1u;
    bt_record marker;
    bt_log_placeholder(mo.next_epoch, BT_LOG_MARKER_SEQ, &marker);
    marker.status = 0;
    bt_record_encode(&marker, mo.inflight_raw);
    mo.durable = false;
    mo.inflight = 1 + H_ERASE;
    bt_log_status st = bt_log_erase(log);
    mo.inflight = 0;
    if (trace) {
        fprintf(stderr, "erase to epoch %u: %d, committed %d; log epoch %u\n", mo.next_epoch,
                st, mo.durable, log->epoch);
    }
    if (st == BT_LOG_OK && !mo.durable) {
        fail("erase: OK without a durable write");
    }
    if (mo.durable) {
        mo.epoch = mo.next_epoch;
        memset(mo.state, 0, sizeof mo.state);
        mo.unreadable_slot = mo.unreadable_slot || mo.fault.cls == FC_UNREAD_BOTH;
        mo.destroyed = -1;
    }
}

/* Operations from..n_ops-1 until the power dies; returns the index it died in. */
static uint32_t run_ops(bt_log *log, bool *mounted, const h_case *c, uint32_t from)
{
    uint32_t i = from;
    for (; i < c->n_ops && !sim.dead && !mo.failed; i++) {
        if (!*mounted) {
            *mounted = mount(log) == BT_LOG_OK;
            if (sim.dead) {
                break; /* the cut struck the mount itself */
            }
            if (!*mounted) {
                continue; /* the memory does not answer: nothing can be stored */
            }
            check_log(log, "mount");
        }
        const h_op *op = &c->ops[i];
        if (op->kind == H_APPEND) {
            run_append(log, op->id);
        } else if (op->kind == H_ERASE) {
            run_erase(log);
        } else {
            *mounted = false;
        }
    }
    return i;
}

/* After everything: the log holds what was committed, takes a new record, and a mount
 * after that agrees. */
static void final_check(const char *when)
{
    bt_log log;
    if (mount(&log) != BT_LOG_OK) {
        fail("%s: mount fails", when);
        return;
    }
    check_log(&log, when);
    if (mo.failed) {
        return;
    }
    /* a fault of the part may still strike this append (a transient one: the device's
     * next record then goes in) */
    bool taken = false;
    for (int t = 0; t < 3 && !taken && !mo.failed && !bt_log_full(&log); t++) {
        uint32_t seq = log.count;
        run_append(&log, 60000u + (uint32_t)t);
        taken = seq < slots() && mo.state[seq] == S_COMMITTED;
    }
    if (!taken && !bt_log_full(&log) && mo.fault.cls != FC_WEAR && !mo.failed) {
        fail("%s: new records are refused", when);
        return;
    }
    bt_log again;
    if (mount(&again) != BT_LOG_OK) {
        fail("%s: mount after the new record fails", when);
        return;
    }
    check_log(&again, when);
}

const char *h_run(const h_case *c, const h_fault *f, uint32_t cut, uint32_t tear_seed,
                  uint32_t *writes)
{
    memset(&mo, 0, sizeof mo);
    mo.destroyed = -1;
    trace = getenv("H_TRACE") != NULL;
    mo.fault = *f;
    xmem_sim_init(&sim, c->size, c->page, tear_seed);
    xmem_sim_observe(&sim, observe, NULL);
    if (h_strikes_before(f->cls)) {
        arm_before(f);
    }
    xmem_sim_cut_after(&sim, cut);
    bt_log log;
    bool mounted = false;
    uint32_t stopped = run_ops(&log, &mounted, c, 0);
    if (mo.epoch == 0 && mounted) {
        mo.epoch = log.epoch;
    }
    *writes = sim.writes;
    bool was_cut = sim.dead;
    xmem_sim_power_on(&sim);
    if (!h_strikes_before(f->cls) && f->cls != FC_NONE) {
        /* the recovery mount sees the committed state; then the fault strikes it */
        if (mount(&log) != BT_LOG_OK) {
            fail("recovery mount fails");
        }
        check_log(&log, "recovery mount");
        strike_after(f->cls, cut + f->at);
    }
    if (was_cut && c->reentrant && !mo.failed) {
        /* as littlefs's reentrant tests: after the power comes back the case goes on,
         * from the operation the cut interrupted */
        final_check("after the cut");
        mounted = false;
        xmem_sim_cut_after(&sim, 0);
        (void)run_ops(&log, &mounted, c, stopped > 0 ? stopped - 1u : 0u);
    }
    final_check(was_cut ? "at the end" : "without a cut");
    return mo.failed ? mo.why : NULL;
}
