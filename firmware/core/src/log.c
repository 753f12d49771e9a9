/* The mirrored record log; the format and the rules are docs/log-format.md. */
#include "bt/log.h"

#include <string.h>

#include "bt/crc.h"

#define LOG_MAGIC 0x474C5442u /* "BTLG" */
#define HEADER_SIZE 20u

/* What one copy of a slot holds, as far as the current epoch is concerned. */
typedef enum {
    COPY_BLANK,  /* erased (all 0xFF) or zeroed: never written */
    COPY_OTHER,  /* a valid block that is no record of this epoch: stale, marker, foreign */
    COPY_LIVE,   /* a record of this epoch that may sit in this slot */
    COPY_BAD,    /* readable, but fails its CRC on every read: torn or damaged */
    COPY_UNREAD, /* every read failed */
} copy_kind;

typedef struct {
    copy_kind kind;
    uint32_t epoch; /* of a valid block */
    uint32_t seq;
    uint8_t raw[BT_RECORD_SIZE];
} slot_copy;

/* State of one mount scan. */
typedef struct {
    uint32_t max_epoch; /* newest epoch of any valid block seen */
    bool any_valid;     /* some block passed its CRC */
    bool any_unread;
} scan_info;

/* How a write ended, as its read-back tells. */
typedef enum {
    WRITE_DURABLE, /* the memory holds the bytes (whatever the write call said) */
    WRITE_WRONG,   /* the memory holds something else */
    WRITE_UNKNOWN, /* no read-back answered: the bytes may or may not be there */
} write_result;

static uint32_t half(const bt_xmem *mem)
{
    return mem->size / 2u;
}

static uint32_t slot_addr(const bt_xmem *mem, int copy, uint32_t slot)
{
    return (uint32_t)copy * half(mem) + mem->page_size + slot * BT_RECORD_SIZE;
}

static uint32_t per_page(const bt_log *log)
{
    return log->mem->page_size / BT_RECORD_SIZE;
}

static uint32_t page_of(const bt_log *log, uint32_t slot)
{
    return slot / per_page(log);
}

static bool twin_known(const bt_log *log, uint32_t seq)
{
    return (log->twin[seq / 8u] >> (seq % 8u)) & 1u;
}

static void twin_set(bt_log *log, uint32_t seq)
{
    log->twin[seq / 8u] = (uint8_t)(log->twin[seq / 8u] | (1u << (seq % 8u)));
}

uint32_t bt_log_capacity(uint32_t size, uint32_t page_size)
{
    if (page_size < BT_RECORD_SIZE || page_size % BT_RECORD_SIZE != 0 || size / 2u <= page_size) {
        return 0;
    }
    return (size / 2u - page_size) / BT_RECORD_SIZE;
}

bool bt_log_full(const bt_log *log)
{
    return log->next_slot >= log->capacity;
}

void bt_log_placeholder(uint32_t epoch, uint32_t seq, bt_record *rec)
{
    memset(rec, 0, sizeof *rec);
    rec->epoch = epoch;
    rec->seq = seq;
    rec->status = BT_REC_DAMAGED;
    rec->module_temp_c100 = INT16_MIN;
    rec->borehole_temp_c100 = INT16_MIN;
}

/* Write, then read back; the only way this module changes the memory. The read-back
 * decides, not the write call: a part may report a failure for a write that took (an
 * acknowledge-polling timeout after the write cycle started), or success for one that
 * did not. A read-back that differs is read again, in case the read, not the cell, lied. */
static write_result durable_write(const bt_xmem *mem, uint32_t addr, const uint8_t *buf,
                                  size_t len)
{
    uint8_t check[BT_RECORD_SIZE > HEADER_SIZE ? BT_RECORD_SIZE : HEADER_SIZE];
    (void)mem->write(mem->ctx, addr, buf, len);
    bool answered = false;
    for (uint32_t t = 0; t < BT_LOG_READ_TRIES; t++) {
        if (mem->read(mem->ctx, addr, check, len) != 0) {
            continue;
        }
        if (memcmp(check, buf, len) == 0) {
            return WRITE_DURABLE;
        }
        answered = true;
    }
    return answered ? WRITE_WRONG : WRITE_UNKNOWN;
}

static void header_encode(const bt_xmem *mem, uint32_t epoch, uint8_t out[HEADER_SIZE])
{
    bt_put_u32(out + 0, LOG_MAGIC);
    bt_put_u16(out + 4, BT_LOG_FORMAT_VERSION);
    bt_put_u16(out + 6, BT_RECORD_SIZE);
    bt_put_u32(out + 8, mem->size);
    bt_put_u32(out + 12, epoch);
    bt_put_u32(out + 16, bt_crc32(BT_CRC32_INIT, out, 16));
}

static bool header_valid(const bt_xmem *mem, const uint8_t buf[HEADER_SIZE])
{
    return bt_get_u32(buf + 16) == bt_crc32(BT_CRC32_INIT, buf, 16) &&
           bt_get_u32(buf) == LOG_MAGIC && bt_get_u16(buf + 4) == BT_LOG_FORMAT_VERSION &&
           bt_get_u16(buf + 6) == BT_RECORD_SIZE && bt_get_u32(buf + 8) == mem->size;
}

/* The epoch of a valid header, or 0 (missing, torn, or unreadable: *unread is set). A
 * header failing its CRC is read again before it counts as damaged. */
static uint32_t header_read(const bt_xmem *mem, int copy, bool *unread)
{
    uint8_t buf[HEADER_SIZE];
    *unread = true;
    for (uint32_t t = 0; t < BT_LOG_READ_TRIES; t++) {
        if (mem->read(mem->ctx, (uint32_t)copy * half(mem), buf, sizeof buf) != 0) {
            continue;
        }
        *unread = false;
        if (header_valid(mem, buf)) {
            return bt_get_u32(buf + 12);
        }
    }
    return 0;
}

static bool header_write(const bt_xmem *mem, int copy, uint32_t epoch)
{
    uint8_t buf[HEADER_SIZE];
    header_encode(mem, epoch, buf);
    return durable_write(mem, (uint32_t)copy * half(mem), buf, sizeof buf) == WRITE_DURABLE;
}

static bool all_bytes(const uint8_t *p, size_t n, uint8_t v)
{
    for (size_t i = 0; i < n; i++) {
        if (p[i] != v) {
            return false;
        }
    }
    return true;
}

/* Read and classify one copy of `slot` against `epoch`. A copy that fails its CRC is read
 * again (up to BT_LOG_READ_TRIES reads in all): one misread is no damaged record. */
static void read_copy(const bt_xmem *mem, uint32_t epoch, int copy, uint32_t slot,
                      slot_copy *c, scan_info *info)
{
    c->epoch = 0;
    c->seq = 0;
    c->kind = COPY_UNREAD;
    bt_record rec;
    bool valid = false;
    for (uint32_t t = 0; t < BT_LOG_READ_TRIES && !valid; t++) {
        if (mem->read(mem->ctx, slot_addr(mem, copy, slot), c->raw, BT_RECORD_SIZE) != 0) {
            continue;
        }
        valid = bt_record_decode(c->raw, &rec) == 0;
        if (!valid) {
            bool blank = all_bytes(c->raw, BT_RECORD_SIZE, 0xFF) ||
                         all_bytes(c->raw, BT_RECORD_SIZE, 0);
            c->kind = blank ? COPY_BLANK : COPY_BAD;
            if (blank) {
                return;
            }
        }
    }
    if (!valid) {
        if (c->kind == COPY_UNREAD && info != NULL) {
            info->any_unread = true;
        }
        return;
    }
    c->epoch = rec.epoch;
    c->seq = rec.seq;
    if (info != NULL) {
        info->any_valid = true;
        info->max_epoch = rec.epoch > info->max_epoch ? rec.epoch : info->max_epoch;
    }
    /* record k sits in a slot at or after k: anything else is misplaced */
    c->kind = rec.epoch == epoch && rec.seq <= slot ? COPY_LIVE : COPY_OTHER;
}

static bool lost(const slot_copy *c)
{
    return c->kind == COPY_BAD || c->kind == COPY_UNREAD;
}

/* A slot whose copies may hide a committed record nobody can read any more: neither
 * copy is valid, and one still carries this epoch in its first bytes, or neither can be
 * read at all. A torn copy beside a sound one, the garbage or damaged records of older
 * epochs, and a torn erase marker (its sequence number is the marker's: no record has
 * it) are not. */
static bool claims_epoch(const slot_copy *c, uint32_t epoch)
{
    return c->kind == COPY_BAD && bt_get_u32(c->raw) == epoch &&
           bt_get_u32(c->raw + 4) != BT_LOG_MARKER_SEQ;
}

static bool damaged_candidate(const slot_copy *a, const slot_copy *b, uint32_t epoch)
{
    if (!lost(a) || !lost(b)) {
        return false;
    }
    return (a->kind == COPY_UNREAD && b->kind == COPY_UNREAD) || claims_epoch(a, epoch) ||
           claims_epoch(b, epoch);
}

/* Both copies of slot s; *rec is the live one (A first) or NULL. */
static const slot_copy *read_slot(const bt_log *log, uint32_t s, slot_copy *a, slot_copy *b,
                                  scan_info *info)
{
    read_copy(log->mem, log->epoch, 0, s, a, info);
    read_copy(log->mem, log->epoch, 1, s, b, info);
    return a->kind == COPY_LIVE ? a : b->kind == COPY_LIVE ? b : NULL;
}

static bool complete(const slot_copy *a, const slot_copy *b)
{
    return a->kind == COPY_LIVE && b->kind == COPY_LIVE &&
           memcmp(a->raw, b->raw, BT_RECORD_SIZE) == 0;
}

/* Two different blocks carry one seq of this epoch (a number used again after an append
 * whose copy was there after all, as firmware 1.1 and older did): the one with two
 * matching copies was acknowledged, a lone copy A was an append that failed; with both
 * alike, the later one, written after the earlier was found missing. Whether the new
 * slot s replaces the home indexed so far. */
static bool wins_conflict(const bt_log *log, uint32_t home, const slot_copy *a,
                          const slot_copy *b)
{
    slot_copy ha, hb;
    (void)read_slot(log, home, &ha, &hb, NULL);
    return complete(a, b) || !complete(&ha, &hb);
}

/* Index every slot for log->epoch (no writes): record k -> the slot of its block, seq
 * numbers with no block -> damaged. Duplicates (same bytes) are second homes. */
static void scan(bt_log *log, scan_info *info)
{
    const bt_xmem *mem = log->mem;
    uint32_t pending = 0;     /* damage candidates after the newest record's slot */
    uint32_t last_record = 0; /* slot of the block with the highest seq, +1 */
    uint32_t in_use = 0;      /* one past the last slot holding a live block */
    uint32_t last_candidate = 0;
    log->count = log->damaged = 0;
    memset(log->twin, 0, sizeof log->twin);
    for (uint32_t s = 0; s < log->capacity; s++) {
        log->slot_of[s] = BT_LOG_NO_SLOT;
    }
    for (uint32_t s = 0; s < log->capacity; s++) {
        if (mem->keepalive != NULL) {
            mem->keepalive(mem->ctx);
        }
        slot_copy a, b;
        const slot_copy *rec = read_slot(log, s, &a, &b, info);
        if (rec != NULL) {
            uint32_t k = rec->seq;
            in_use = s + 1u;
            if (log->slot_of[k] == BT_LOG_NO_SLOT) {
                log->slot_of[k] = (uint16_t)s;
            } else {
                slot_copy ha, hb;
                const slot_copy *h = read_slot(log, log->slot_of[k], &ha, &hb, NULL);
                if (h != NULL && memcmp(h->raw, rec->raw, BT_RECORD_SIZE) == 0) {
                    twin_set(log, k); /* a second home of the same record */
                } else if (h == NULL || wins_conflict(log, log->slot_of[k], &a, &b)) {
                    log->slot_of[k] = (uint16_t)s;
                }
            }
            if (k >= log->count) {
                log->count = k + 1u;
                last_record = s + 1u;
                pending = 0;
            }
        } else if (damaged_candidate(&a, &b, log->epoch) && s >= last_record) {
            pending++;
            last_candidate = s + 1u;
        }
    }
    /* after the newest record, nothing tells a damaged record from garbage but its place:
     * report it damaged rather than lose a committed record without a word */
    log->count += pending;
    for (uint32_t k = 0; k < log->count; k++) {
        log->damaged += log->slot_of[k] == BT_LOG_NO_SLOT;
    }
    log->end_slot = in_use > last_candidate ? in_use : last_candidate;
    log->next_slot = log->end_slot;
}

/* Formatting: blank copy A (else B) of every slot that would read as a damaged record. */
static void blank_candidates(bt_log *log)
{
    uint8_t blank[BT_RECORD_SIZE];
    memset(blank, 0xFF, sizeof blank);
    for (uint32_t s = 0; s < log->capacity; s++) {
        slot_copy a, b;
        (void)read_slot(log, s, &a, &b, NULL);
        if (damaged_candidate(&a, &b, log->epoch) &&
            durable_write(log->mem, slot_addr(log->mem, 0, s), blank, sizeof blank) !=
                WRITE_DURABLE) {
            (void)durable_write(log->mem, slot_addr(log->mem, 1, s), blank, sizeof blank);
        }
    }
}

/* The newest epoch slot 0 shows (an erase writes its marker there first): with it, a
 * mount after an erase cut before its headers needs one scan, not two. */
static uint32_t slot0_epoch(const bt_xmem *mem)
{
    uint32_t e = 0;
    for (int copy = 0; copy < 2; copy++) {
        slot_copy c;
        read_copy(mem, 0, copy, 0, &c, NULL);
        if (c.kind == COPY_OTHER || c.kind == COPY_LIVE) {
            e = c.epoch > e ? c.epoch : e;
        }
    }
    return e;
}

static bool page_guard(bt_log *log, int copy, uint32_t s);

/* A second home for a record whose only good copy is about to be put at risk: both copies
 * in a fresh slot on a page of its own (never `avoid`'s page). */
static bool place_twin(bt_log *log, const uint8_t raw[BT_RECORD_SIZE], uint32_t avoid)
{
    uint32_t s = log->next_slot;
    if (s % per_page(log) != 0 || page_of(log, s) == page_of(log, avoid)) {
        s += per_page(log) - s % per_page(log); /* a page nobody uses yet */
    }
    if (s >= log->capacity) {
        return false;
    }
    log->next_slot = s;
    if (!page_guard(log, 0, s) ||
        durable_write(log->mem, slot_addr(log->mem, 0, s), raw, BT_RECORD_SIZE) !=
            WRITE_DURABLE) {
        log->next_slot = s + 1u;
        return false;
    }
    log->next_slot = log->end_slot = s + 1u;
    return page_guard(log, 1, s) &&
           durable_write(log->mem, slot_addr(log->mem, 1, s), raw, BT_RECORD_SIZE) ==
               WRITE_DURABLE;
}

/* Make a write of copy `copy` of slot s safe against a tear of its page, which may garble
 * that copy of every slot on the page:
 * - an unused slot whose other copy is bad would read as a damaged record: its bad copies
 *   are blanked first (one that cannot be blanked or read makes the page unsafe);
 * - a slot in use whose only good copy is on this page gets a second home first.
 * False when the page must not be written. */
static bool page_guard(bt_log *log, int copy, uint32_t s)
{
    uint8_t blank[BT_RECORD_SIZE];
    memset(blank, 0xFF, sizeof blank);
    uint32_t first = s - s % per_page(log);
    uint32_t end = first + per_page(log) < log->capacity ? first + per_page(log) : log->capacity;
    for (uint32_t j = first; j < end; j++) {
        slot_copy c[2];
        const slot_copy *rec = read_slot(log, j, &c[0], &c[1], NULL);
        if (j >= log->end_slot) {
            for (int x = 0; x < 2; x++) {
                if (j == s && x == copy) {
                    continue; /* about to be written */
                }
                if (c[x].kind == COPY_UNREAD ||
                    (c[x].kind == COPY_BAD &&
                     durable_write(log->mem, slot_addr(log->mem, x, j), blank, sizeof blank) !=
                         WRITE_DURABLE)) {
                    return false;
                }
            }
        } else if (j != s && rec == &c[copy] && !complete(&c[0], &c[1]) &&
                   log->slot_of[rec->seq] == j && !twin_known(log, rec->seq)) {
            /* (a block that lost its seq to another is no record: it gets no home) */
            uint32_t seq = rec->seq;
            if (!place_twin(log, rec->raw, j)) {
                return false;
            }
            twin_set(log, seq);
        }
    }
    return true;
}

/* Rewrite the copies of indexed records that differ from their good one. */
static void repair(bt_log *log)
{
    for (uint32_t k = 0; k < log->count; k++) {
        uint16_t s = log->slot_of[k];
        if (s == BT_LOG_NO_SLOT) {
            continue;
        }
        slot_copy c[2];
        const slot_copy *rec = read_slot(log, s, &c[0], &c[1], NULL);
        if (rec == NULL || complete(&c[0], &c[1])) {
            continue;
        }
        int to = rec == &c[0] ? 1 : 0;
        uint8_t raw[BT_RECORD_SIZE];
        memcpy(raw, rec->raw, sizeof raw);
        if (page_guard(log, to, s) &&
            durable_write(log->mem, slot_addr(log->mem, to, s), raw, BT_RECORD_SIZE) ==
                WRITE_DURABLE) {
            log->repaired++;
        } else {
            log->unrepaired++;
        }
    }
}

bt_log_status bt_log_mount(bt_log *log, const bt_xmem *mem)
{
    memset(log, 0, sizeof *log);
    log->mem = mem;
    log->capacity = bt_log_capacity(mem->size, mem->page_size);
    if (log->capacity == 0 || log->capacity > BT_LOG_MAX_SLOTS) {
        return BT_LOG_GEOMETRY;
    }
    bool unread_a, unread_b;
    uint32_t ea = header_read(mem, 0, &unread_a);
    uint32_t eb = header_read(mem, 1, &unread_b);
    if (unread_a && unread_b) {
        return BT_LOG_EIO; /* the memory does not answer: decide nothing */
    }
    uint32_t e0 = slot0_epoch(mem);
    uint32_t epoch = ea > eb ? ea : eb;
    log->epoch = e0 > epoch ? e0 : epoch;
    scan_info info = {0, false, false};
    if (log->epoch == 0) {
        log->epoch = 1; /* no header: first look at the records with the first epoch */
    }
    scan(log, &info);
    if (info.max_epoch > log->epoch) {
        /* the epoch only grows: a valid block of a newer epoch than the headers say means
         * they are stale or lost, and the records themselves tell the current one */
        log->epoch = info.max_epoch;
        scan(log, &info);
    }
    if (ea == 0 && eb == 0 && e0 == 0 && !info.any_valid) {
        if (info.any_unread) {
            return BT_LOG_EIO; /* unformatted or unreadable: cannot tell */
        }
        /* an unformatted memory: whatever it holds is no record, and once the headers
         * exist no leftover garbage may read as a damaged one */
        blank_candidates(log);
        log->count = log->damaged = log->next_slot = log->end_slot = 0;
    }
    repair(log);
    for (int copy = 0; copy < 2; copy++) {
        if ((copy == 0 ? ea : eb) != log->epoch) {
            if (header_write(mem, copy, log->epoch)) {
                log->repaired++;
            } else {
                log->unrepaired++;
            }
        }
    }
    return BT_LOG_OK;
}

/* Copy `copy` of slot s, guarded against a tear of its page. */
static write_result write_copy(bt_log *log, int copy, uint32_t s, const uint8_t *raw)
{
    if (!page_guard(log, copy, s)) {
        return WRITE_WRONG;
    }
    return durable_write(log->mem, slot_addr(log->mem, copy, s), raw, BT_RECORD_SIZE);
}

/* After every slot tried failed: was copy A there after all? The slot whose copy reads
 * back as the record is its home; with some slot unreadable nobody can tell. */
static write_result find_landed(const bt_log *log, const uint32_t *tried, uint32_t n,
                                const uint8_t raw[BT_RECORD_SIZE], uint32_t *home)
{
    write_result r = WRITE_WRONG;
    for (uint32_t i = 0; i < n; i++) {
        slot_copy c;
        read_copy(log->mem, log->epoch, 0, tried[i], &c, NULL);
        if (c.kind == COPY_LIVE && memcmp(c.raw, raw, BT_RECORD_SIZE) == 0) {
            *home = tried[i];
            return WRITE_DURABLE;
        }
        r = c.kind == COPY_UNREAD ? WRITE_UNKNOWN : r;
    }
    return r;
}

bt_log_status bt_log_append(bt_log *log, bt_record *rec)
{
    if (log->remount && bt_log_mount(log, log->mem) != BT_LOG_OK) {
        return BT_LOG_EIO; /* whether the last erase happened is unknown yet */
    }
    uint8_t raw[BT_RECORD_SIZE];
    rec->epoch = log->epoch;
    rec->seq = log->count;
    bt_record_encode(rec, raw);
    uint32_t tried[BT_LOG_SLOT_TRIES];
    uint32_t n_tried = 0, home = 0, t = 0;
    bool committed = false;
    for (; t < BT_LOG_SLOT_TRIES && !committed && !bt_log_full(log); t++) {
        uint32_t s = log->next_slot;
        if (!page_guard(log, 0, s)) {
            uint32_t skip = per_page(log) - s % per_page(log);
            log->retired += skip;
            log->next_slot = s + skip;
            continue;
        }
        if (log->next_slot != s) {
            continue; /* a neighbour got a second home there: s is in use now */
        }
        log->next_slot = s + 1u;
        write_result a = durable_write(log->mem, slot_addr(log->mem, 0, s), raw, BT_RECORD_SIZE);
        if (a == WRITE_DURABLE) {
            home = s;
            committed = true;
        } else {
            log->retired++;
            tried[n_tried++] = s;
            if (a == WRITE_UNKNOWN && s + 1u < log->capacity && page_of(log, s + 1u) == page_of(log, s)) {
                /* the copy may be there, the record's only one: no tear of its page */
                log->retired += per_page(log) - (s + 1u) % per_page(log);
                log->next_slot = s + 1u + per_page(log) - (s + 1u) % per_page(log);
            }
        }
    }
    if (!committed) {
        write_result found = find_landed(log, tried, n_tried, raw, &home);
        if (found == WRITE_UNKNOWN) {
            /* copy A may be there: its seq is used up, never given to another record */
            log->end_slot = log->next_slot;
            log->slot_of[log->count++] = BT_LOG_NO_SLOT;
            log->damaged++;
        }
        if (found != WRITE_DURABLE) {
            return bt_log_full(log) ? BT_LOG_FULL : BT_LOG_EIO;
        }
    }
    /* committed: copy A is durable */
    log->slot_of[log->count++] = (uint16_t)home;
    log->end_slot = log->next_slot;
    if (write_copy(log, 1, home, raw) == WRITE_DURABLE) {
        return BT_LOG_OK;
    }
    /* one copy only: the same record again on another page, so that a later tear of
     * this page cannot take it */
    log->single++;
    if (log->next_slot < log->capacity && page_of(log, log->next_slot) == page_of(log, home)) {
        log->next_slot += per_page(log) - log->next_slot % per_page(log);
    }
    for (; t < BT_LOG_SLOT_TRIES && !bt_log_full(log); t++) {
        uint32_t s = log->next_slot;
        if (!page_guard(log, 0, s) || log->next_slot != s) {
            log->next_slot = log->next_slot == s ? s + 1u : log->next_slot;
            log->retired++;
            continue;
        }
        log->next_slot = s + 1u;
        if (durable_write(log->mem, slot_addr(log->mem, 0, s), raw, BT_RECORD_SIZE) !=
            WRITE_DURABLE) {
            log->retired++;
            continue;
        }
        log->end_slot = s + 1u;
        if (write_copy(log, 1, s, raw) == WRITE_DURABLE) {
            twin_set(log, rec->seq);
            return BT_LOG_OK;
        }
    }
    return BT_LOG_OK;
}

bt_log_status bt_log_read_raw(const bt_log *log, uint32_t index, uint8_t out[BT_RECORD_SIZE])
{
    if (index >= log->count) {
        return BT_LOG_RANGE;
    }
    uint16_t s = log->slot_of[index];
    bool unread = false;
    if (s != BT_LOG_NO_SLOT) {
        for (int copy = 0; copy < 2; copy++) {
            slot_copy c;
            read_copy(log->mem, log->epoch, copy, s, &c, NULL);
            if (c.kind == COPY_LIVE && c.seq == index) {
                memcpy(out, c.raw, BT_RECORD_SIZE);
                return BT_LOG_OK;
            }
            unread = unread || c.kind == COPY_UNREAD;
        }
        if (unread) {
            return BT_LOG_EIO; /* perhaps transient: the PC asks again */
        }
    }
    bt_record ph;
    bt_log_placeholder(log->epoch, index, &ph);
    bt_record_encode(&ph, out);
    return BT_LOG_DAMAGED;
}

bt_log_status bt_log_read(const bt_log *log, uint32_t index, bt_record *rec)
{
    uint8_t raw[BT_RECORD_SIZE];
    bt_log_status st = bt_log_read_raw(log, index, raw);
    if (st >= 0) {
        (void)bt_record_decode(raw, rec);
    }
    return st;
}

/* The writes of an erase: the marker to both copies of slot 0, the two headers. */
enum { ERASE_MARKER_A, ERASE_HEADER_A, ERASE_HEADER_B, ERASE_MARKER_B, ERASE_WRITES };

/* Whether copy `copy` of slot 0 holds a valid block, or neither copy does (then a write
 * of the other copy cannot make slot 0 any worse). */
static bool other_copy_sound(const bt_log *log, int copy)
{
    slot_copy c, d;
    read_copy(log->mem, log->epoch, copy, 0, &c, NULL);
    if (c.kind == COPY_LIVE || c.kind == COPY_OTHER) {
        return true;
    }
    read_copy(log->mem, log->epoch, 1 - copy, 0, &d, NULL);
    return d.kind != COPY_LIVE && d.kind != COPY_OTHER;
}

/* Whether erase write t would go over a block that tells the current epoch. */
static bool tells_epoch(const bt_log *log, int t)
{
    bool unread;
    if (t == ERASE_HEADER_A || t == ERASE_HEADER_B) {
        return header_read(log->mem, t == ERASE_HEADER_B, &unread) == log->epoch;
    }
    slot_copy c;
    read_copy(log->mem, log->epoch, t == ERASE_MARKER_B, 0, &c, NULL);
    return (c.kind == COPY_LIVE || c.kind == COPY_OTHER) && c.epoch == log->epoch;
}

bt_log_status bt_log_erase(bt_log *log)
{
    if (log->remount && bt_log_mount(log, log->mem) != BT_LOG_OK) {
        return BT_LOG_EIO; /* whether the last erase happened is unknown yet */
    }
    if (log->epoch == UINT32_MAX) {
        return BT_LOG_FULL; /* four billion erases: the epochs are used up */
    }
    uint32_t next = log->epoch + 1u;
    bt_record marker;
    bt_log_placeholder(next, BT_LOG_MARKER_SEQ, &marker);
    marker.status = 0;
    uint8_t raw[BT_RECORD_SIZE];
    bt_record_encode(&marker, raw);
    /* until the erase commits the old log must survive a cut: the marker goes over copy A
     * of slot 0, so a record 0 whose only good copy that is gets a second home first, and
     * the page's neighbour is guarded as for any write (both at best effort: the erase is
     * never refused for them) */
    slot_copy a, b;
    const slot_copy *rec0 = read_slot(log, 0, &a, &b, NULL);
    if (rec0 == &a && !complete(&a, &b) && !twin_known(log, a.seq) &&
        place_twin(log, a.raw, 0)) {
        twin_set(log, a.seq);
    }
    (void)page_guard(log, 0, 0);
    /* The first of the four writes that is durable commits the erase; mount repairs the
     * rest. Until then no write goes over the last block that tells the current epoch (a
     * failing write there, on a worn page, brought erased records back), and a copy of
     * slot 0 gets the marker only while the other copy is sound (so a bad copy B is
     * written first): two garbled copies would read as a damaged record. */
    bool tells[ERASE_WRITES];
    uint32_t n_tells = 0;
    for (int t = 0; t < ERASE_WRITES; t++) {
        tells[t] = tells_epoch(log, t);
        n_tells += tells[t];
    }
    for (uint32_t k = 1; k < log->count; k++) {
        if (log->slot_of[k] != BT_LOG_NO_SLOT) {
            n_tells++; /* a record beyond slot 0 tells it too, and no erase write takes it */
            break;
        }
    }
    uint8_t h[HEADER_SIZE];
    header_encode(log->mem, next, h);
    write_result res[ERASE_WRITES];
    bool written[ERASE_WRITES] = {false, false, false, false};
    bool done = false, unknown = false;
    for (int pass = 0; pass < 2; pass++) {
        for (int t = 0; t < ERASE_WRITES; t++) {
            bool in_slot0 = t == ERASE_MARKER_A || t == ERASE_MARKER_B;
            if (written[t] || (!done && tells[t] && n_tells == 1) ||
                (in_slot0 && !other_copy_sound(log, t == ERASE_MARKER_A ? 1 : 0))) {
                continue;
            }
            bool header = t == ERASE_HEADER_A || t == ERASE_HEADER_B;
            int copy = t == ERASE_HEADER_B || t == ERASE_MARKER_B;
            res[t] = header ? durable_write(log->mem, (uint32_t)copy * half(log->mem), h, sizeof h)
                            : durable_write(log->mem, slot_addr(log->mem, copy, 0), raw,
                                            BT_RECORD_SIZE);
            written[t] = true;
            n_tells -= tells[t];
            done |= res[t] == WRITE_DURABLE;
            unknown |= res[t] == WRITE_UNKNOWN;
        }
    }
    bool unread;
    if (!done && unknown) {
        /* a write nobody could read back may have taken, and then the erase happened:
         * look again; if the memory still does not tell, the next append mounts first */
        slot_copy m;
        read_copy(log->mem, next, 0, 0, &m, NULL);
        done = (m.kind == COPY_OTHER && m.epoch == next && m.seq == BT_LOG_MARKER_SEQ) ||
               header_read(log->mem, 0, &unread) == next ||
               header_read(log->mem, 1, &unread) == next;
        log->remount = !done;
    }
    if (!done) {
        return BT_LOG_EIO;
    }
    log->epoch = next;
    log->count = log->damaged = log->next_slot = log->end_slot = 0;
    memset(log->twin, 0, sizeof log->twin);
    return BT_LOG_OK;
}

bt_log_status bt_log_crc32(const bt_log *log, uint32_t *crc)
{
    uint32_t c = BT_CRC32_INIT;
    for (uint32_t k = 0; k < log->count; k++) {
        uint8_t raw[BT_RECORD_SIZE];
        if (bt_log_read_raw(log, k, raw) < 0) {
            return BT_LOG_EIO;
        }
        c = bt_crc32(c, raw, BT_RECORD_SIZE);
    }
    *crc = c;
    return BT_LOG_OK;
}
