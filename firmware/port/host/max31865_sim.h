/* Simulated MAX31865 with a PT100: register file, one-shot conversions with the ADC's
 * truncation, threshold faults and injected wiring faults. */
#ifndef BT_MAX31865_SIM_H
#define BT_MAX31865_SIM_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint8_t regs[8];
    double rtd_ohm;       /* the probe's resistance now */
    double r_ref_true;    /* the board's actual reference resistor */
    uint8_t inject;       /* fault status bits that the detection cycle will find */
    int cycle_polls;      /* reads left before an automatic fault cycle finishes */
    int fail_bus;         /* nonzero: every transfer fails */
    uint32_t conversions;
} max31865_sim;

void max31865_sim_init(max31865_sim *s, double r_ref_true);

/* The SPI transfer function for bt_max31865.transfer (ctx = the simulator). */
int max31865_sim_transfer(void *ctx, const uint8_t *tx, uint8_t *rx, size_t len);

#endif
