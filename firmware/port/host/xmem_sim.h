/* Simulated external EEPROM for the host port and the tests: RAM-backed, page writes,
 * and power cuts that tear the page being written. */
#ifndef BT_XMEM_SIM_H
#define BT_XMEM_SIM_H

#include <stdbool.h>
#include <stdint.h>

#include "bt/xmem.h"

#define XMEM_SIM_MAX_SIZE (256u * 1024u)

typedef struct {
    uint8_t data[XMEM_SIM_MAX_SIZE];
    uint32_t size;
    uint32_t page_size;
    uint32_t writes;        /* page writes so far */
    uint32_t cut_at_write;  /* power fails during this write (1-based); 0 = never */
    bool dead;              /* power is off: every access fails until xmem_sim_power_on */
    uint32_t rng;           /* state of the garbage generator for torn pages */
    bt_xmem port;
} xmem_sim;

/* Initialise with erased contents (0xFF) and return the HAL view. */
const bt_xmem *xmem_sim_init(xmem_sim *m, uint32_t size, uint32_t page_size, uint32_t seed);

/* Arrange for power to fail during the n-th page write from now (0: never). */
void xmem_sim_cut_after(xmem_sim *m, uint32_t n);

/* Power back on (a reboot); the torn page keeps whatever it was left with. */
void xmem_sim_power_on(xmem_sim *m);

#endif
