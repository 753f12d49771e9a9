/* Simulated external EEPROM for the host port and the tests: RAM-backed, page writes,
 * power cuts that tear the page being written, and the faults real parts have: read
 * errors (transient or permanent), reads that return wrong data without an error, bit
 * flips, stuck-at bits, writes that silently do not take, writes that report a failure
 * although the data took (wholly or partly), and a wear limit per page (in the manner of
 * littlefs's emulated block device). */
#ifndef BT_XMEM_SIM_H
#define BT_XMEM_SIM_H

#include <stdbool.h>
#include <stdint.h>

#include "bt/xmem.h"

#define XMEM_SIM_MAX_SIZE (256u * 1024u)
#define XMEM_SIM_MAX_PAGES (XMEM_SIM_MAX_SIZE / 64u)
#define XMEM_SIM_MAX_FAULTS 8u
#define XMEM_FOREVER 0xFFFFFFFFu /* a read fault that never clears */

typedef struct {
    uint32_t addr, len;   /* reads touching this range fail */
    uint32_t reads_left;  /* how many more times; XMEM_FOREVER: permanent */
    uint32_t from_write;  /* only once this many page writes were made (0: at once) */
} xmem_read_fault;

typedef struct {
    uint32_t addr;
    uint8_t mask, value; /* the bits in mask always hold value */
} xmem_stuck;

typedef enum {
    XMEM_TOOK_NOTHING = 0, /* the write failed and changed nothing */
    XMEM_TOOK_ALL = 1,     /* the write reports failure, but every byte took */
    XMEM_TOOK_PART = 2,    /* the write reports failure, and a first part (not all) took */
} xmem_took;

/* Called after every page write that reached the cells (torn ones included). */
typedef void (*xmem_observer)(void *ctx, uint32_t addr, uint32_t len);

typedef struct {
    uint8_t data[XMEM_SIM_MAX_SIZE];
    uint32_t size;
    uint32_t page_size;
    uint32_t writes;        /* page writes so far */
    uint32_t reads;         /* reads so far */
    uint32_t cut_at_write;  /* power fails during this write (1-based); 0 = never */
    bool dead;              /* power is off: every access fails until xmem_sim_power_on */
    uint32_t rng;           /* state of the garbage generator for torn pages */
    /* faults */
    xmem_read_fault read_faults[XMEM_SIM_MAX_FAULTS];
    uint32_t n_read_faults;
    xmem_stuck stuck[XMEM_SIM_MAX_FAULTS];
    uint32_t n_stuck;
    uint32_t drop_at_write; /* this write (1-based) reports success but does not take */
    uint32_t fail_from, fail_count; /* writes fail_from.. (1-based, count) report failure */
    xmem_took fail_took;            /* ... and what of them took */
    xmem_read_fault lies[XMEM_SIM_MAX_FAULTS]; /* reads that return a flipped bit */
    uint32_t n_lies;
    xmem_observer observer;
    void *observer_ctx;
    uint32_t wear_limit;    /* writes a page takes cleanly; later ones flip a bit (0: none) */
    uint32_t page_writes[XMEM_SIM_MAX_PAGES];
    bt_xmem port;
} xmem_sim;

/* Initialise with erased contents (0xFF), no faults, and return the HAL view. */
const bt_xmem *xmem_sim_init(xmem_sim *m, uint32_t size, uint32_t page_size, uint32_t seed);

/* Arrange for power to fail during the n-th page write from now (0: never). */
void xmem_sim_cut_after(xmem_sim *m, uint32_t n);

/* Power back on (a reboot); the torn page keeps whatever it was left with. */
void xmem_sim_power_on(xmem_sim *m);

/* Reads touching [addr, addr+len) fail the next `count` times (XMEM_FOREVER: always). */
void xmem_sim_fail_reads(xmem_sim *m, uint32_t addr, uint32_t len, uint32_t count);

/* The same, but only from the n-th page write from now on (its read-back included): a
 * part busy after a write it reported, or a bus that fails after a write. */
void xmem_sim_fail_reads_after(xmem_sim *m, uint32_t n, uint32_t addr, uint32_t len,
                               uint32_t count);

/* Flip one stored bit now (a retention error). */
void xmem_sim_flip(xmem_sim *m, uint32_t addr, uint8_t bit);

/* A stuck-at cell: bit `bit` of byte `addr` always reads `value`, whatever is written. */
void xmem_sim_stick(xmem_sim *m, uint32_t addr, uint8_t bit, bool value);

/* The n-th page write from now reports success but leaves the memory unchanged. */
void xmem_sim_drop_after(xmem_sim *m, uint32_t n);

/* Writes n .. n+count-1 from now report failure (-1); `took` says what reached the cells
 * (an acknowledge-polling timeout after the write cycle had started takes it all). */
void xmem_sim_fail_writes(xmem_sim *m, uint32_t n, uint32_t count, xmem_took took);

/* Reads touching [addr, addr+len) return the data with one bit of byte `addr` flipped,
 * and no error, the next `count` times (XMEM_FOREVER: always): a bus glitch, a marginal
 * cell read. */
void xmem_sim_lie_reads(xmem_sim *m, uint32_t addr, uint32_t len, uint32_t count);

/* The same, but only from the n-th page write from now on. */
void xmem_sim_lie_reads_after(xmem_sim *m, uint32_t n, uint32_t addr, uint32_t len,
                              uint32_t count);

/* Call `fn(ctx, addr, len)` after every write that reached the cells (NULL: none). */
void xmem_sim_observe(xmem_sim *m, xmem_observer fn, void *ctx);

/* Every page takes `limit` writes cleanly; each later write leaves one bit wrong. */
void xmem_sim_wear_limit(xmem_sim *m, uint32_t limit);

/* Remove every fault (the memory keeps its contents). */
void xmem_sim_clear_faults(xmem_sim *m);

#endif
