/* Simulated external EEPROM for the host port and the tests: RAM-backed, page writes,
 * power cuts that tear the page being written, and the faults real parts have: read
 * errors (transient or permanent), bit flips, stuck-at bits, writes that silently do not
 * take, and a wear limit per page (in the manner of littlefs's emulated block device). */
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
} xmem_read_fault;

typedef struct {
    uint32_t addr;
    uint8_t mask, value; /* the bits in mask always hold value */
} xmem_stuck;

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

/* Flip one stored bit now (a retention error). */
void xmem_sim_flip(xmem_sim *m, uint32_t addr, uint8_t bit);

/* A stuck-at cell: bit `bit` of byte `addr` always reads `value`, whatever is written. */
void xmem_sim_stick(xmem_sim *m, uint32_t addr, uint8_t bit, bool value);

/* The n-th page write from now reports success but leaves the memory unchanged. */
void xmem_sim_drop_after(xmem_sim *m, uint32_t n);

/* Every page takes `limit` writes cleanly; each later write leaves one bit wrong. */
void xmem_sim_wear_limit(xmem_sim *m, uint32_t limit);

/* Remove every fault (the memory keeps its contents). */
void xmem_sim_clear_faults(xmem_sim *m);

#endif
