/* MAX31865 register model. */
#include "max31865_sim.h"

#include <math.h>
#include <string.h>

#include "bt/max31865.h"

void max31865_sim_init(max31865_sim *s, double r_ref_true)
{
    memset(s, 0, sizeof *s);
    s->r_ref_true = r_ref_true;
    s->rtd_ohm = 100.0;
    s->regs[3] = 0xFF; /* high threshold reset value */
    s->regs[4] = 0xFF;
}

static void convert(max31865_sim *s)
{
    double code = s->inject & BT_RTD_FAULT_HIGH ? 32767.0
                  : s->inject & BT_RTD_FAULT_LOW ? 0.0
                                                 : floor(s->rtd_ohm / s->r_ref_true * 32768.0);
    if (code > 32767.0) {
        code = 32767.0;
    }
    if (code < 0.0) {
        code = 0.0;
    }
    uint16_t c = (uint16_t)code;
    uint16_t hi = (uint16_t)(s->regs[3] << 8 | s->regs[4]) >> 1;
    uint16_t lo = (uint16_t)(s->regs[5] << 8 | s->regs[6]) >> 1;
    uint8_t fault = 0;
    if (c >= hi) {
        fault |= BT_RTD_FAULT_HIGH;
    }
    if (c <= lo) {
        fault |= BT_RTD_FAULT_LOW;
    }
    fault |= (uint8_t)(s->inject & (BT_RTD_FAULT_REFIN_HI | BT_RTD_FAULT_REFIN_LO |
                                    BT_RTD_FAULT_RTDIN_LO | BT_RTD_FAULT_VOLTAGE));
    s->regs[7] |= fault;
    uint16_t raw = (uint16_t)(c << 1 | (s->regs[7] ? 1u : 0u));
    s->regs[1] = (uint8_t)(raw >> 8);
    s->regs[2] = (uint8_t)raw;
    s->conversions++;
}

static void write_config(max31865_sim *s, uint8_t v)
{
    if (v & MAX31865_FAULT_CLEAR) {
        s->regs[7] = 0;
        s->regs[2] &= 0xFEu;
        v &= (uint8_t)~MAX31865_FAULT_CLEAR;
    }
    if ((v & MAX31865_FAULT_CYCLE_MASK) == 0x04u) {
        s->regs[7] |= s->inject;
        s->cycle_polls = 2;
    }
    s->regs[0] = v;
    if ((v & MAX31865_ONESHOT) && (v & MAX31865_VBIAS)) {
        convert(s);
        s->regs[0] &= (uint8_t)~MAX31865_ONESHOT;
    }
}

int max31865_sim_transfer(void *ctx, const uint8_t *tx, uint8_t *rx, size_t len)
{
    max31865_sim *s = ctx;
    if (s->fail_bus || len == 0) {
        return -1;
    }
    uint8_t addr = tx[0] & 0x7Fu;
    int write = tx[0] & 0x80u;
    rx[0] = 0xFF;
    for (size_t i = 1; i < len; i++, addr++) {
        if (addr > 7u) {
            rx[i] = 0xFF;
            continue;
        }
        if (write) {
            if (addr == 0) {
                write_config(s, tx[i]);
            } else if (addr >= 3 && addr <= 6) {
                s->regs[addr] = tx[i];
            }
            rx[i] = 0xFF;
        } else {
            if (addr == 0 && s->cycle_polls > 0 && --s->cycle_polls == 0) {
                s->regs[0] &= (uint8_t)~MAX31865_FAULT_CYCLE_MASK;
            }
            rx[i] = s->regs[addr];
        }
    }
    return 0;
}
