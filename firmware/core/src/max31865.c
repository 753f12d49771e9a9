/* MAX31865 driver: register access, one-shot conversion, fault detection cycle. */
#include "bt/max31865.h"

#include "bt/rtd.h"

#define RATED_MIN_C (-50.0)
#define RATED_MAX_C 400.0
#define REG_HIGH_THRESHOLD 0x03u
#define REG_LOW_THRESHOLD 0x05u
#define FAULT_POLLS 10

static uint8_t base_config(const bt_max31865 *dev)
{
    return (uint8_t)((dev->three_wire ? MAX31865_3WIRE : 0u) |
                     (dev->filter_50hz ? MAX31865_FILTER_50HZ : 0u));
}

static int write_regs(const bt_max31865 *dev, uint8_t reg, const uint8_t *data, size_t n)
{
    uint8_t tx[4] = {(uint8_t)(reg | 0x80u), 0, 0, 0};
    uint8_t rx[4];
    for (size_t i = 0; i < n && i < 3u; i++) {
        tx[1 + i] = data[i];
    }
    return dev->transfer(dev->ctx, tx, rx, n + 1u);
}

static int read_regs(const bt_max31865 *dev, uint8_t reg, uint8_t *data, size_t n)
{
    uint8_t tx[4] = {reg, 0, 0, 0};
    uint8_t rx[4] = {0, 0, 0, 0};
    if (n > 3u || dev->transfer(dev->ctx, tx, rx, n + 1u) != 0) {
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        data[i] = rx[1 + i];
    }
    return 0;
}

static int write_config(const bt_max31865 *dev, uint8_t bits)
{
    uint8_t value = (uint8_t)(base_config(dev) | bits);
    return write_regs(dev, MAX31865_REG_CONFIG, &value, 1);
}

static uint16_t threshold(const bt_max31865 *dev, double t_c)
{
    double code = bt_rtd_resistance(dev->r0, t_c) / dev->r_ref * 32768.0;
    if (code > 32767.0) {
        code = 32767.0;
    }
    return (uint16_t)((uint16_t)code << 1);
}

int bt_max31865_init(const bt_max31865 *dev)
{
    uint16_t hi = threshold(dev, RATED_MAX_C), lo = threshold(dev, RATED_MIN_C);
    uint8_t th[2];
    th[0] = (uint8_t)(hi >> 8);
    th[1] = (uint8_t)hi;
    if (write_regs(dev, REG_HIGH_THRESHOLD, th, 2) != 0) {
        return -1;
    }
    th[0] = (uint8_t)(lo >> 8);
    th[1] = (uint8_t)lo;
    if (write_regs(dev, REG_LOW_THRESHOLD, th, 2) != 0) {
        return -1;
    }
    if (write_config(dev, MAX31865_FAULT_CLEAR) != 0) {
        return -1;
    }
    /* read back the configuration to prove the chip is there */
    uint8_t cfg = 0;
    if (read_regs(dev, MAX31865_REG_CONFIG, &cfg, 1) != 0 || (cfg & 0xF1u) != base_config(dev)) {
        return -1;
    }
    return 0;
}

/* Run the automatic fault detection cycle and return the fault status bits. */
static uint8_t fault_cycle(const bt_max31865 *dev)
{
    uint8_t cfg = 0, status = 0;
    if (write_config(dev, MAX31865_FAULT_AUTO) != 0) {
        return BT_RTD_FAULT_BUS;
    }
    for (int i = 0; i < FAULT_POLLS; i++) {
        dev->delay_ms(dev->ctx, 1);
        if (read_regs(dev, MAX31865_REG_CONFIG, &cfg, 1) != 0) {
            return BT_RTD_FAULT_BUS;
        }
        if ((cfg & MAX31865_FAULT_CYCLE_MASK) == 0) {
            break;
        }
    }
    if ((cfg & MAX31865_FAULT_CYCLE_MASK) != 0 ||
        read_regs(dev, MAX31865_REG_FAULT, &status, 1) != 0) {
        return BT_RTD_FAULT_BUS;
    }
    (void)write_config(dev, MAX31865_FAULT_CLEAR);
    return (uint8_t)(status & 0xFCu);
}

bt_rtd_reading bt_max31865_read(const bt_max31865 *dev)
{
    bt_rtd_reading out = {0.0, 0.0, 0, 0};
    uint8_t data[2];
    if (write_config(dev, MAX31865_VBIAS) != 0) {
        out.faults = BT_RTD_FAULT_BUS;
        return out;
    }
    dev->delay_ms(dev->ctx, 10);
    if (write_config(dev, MAX31865_VBIAS | MAX31865_ONESHOT) != 0) {
        out.faults = BT_RTD_FAULT_BUS;
    } else {
        dev->delay_ms(dev->ctx, dev->filter_50hz ? 66u : 55u);
        if (read_regs(dev, MAX31865_REG_RTD_MSB, data, 2) != 0) {
            out.faults = BT_RTD_FAULT_BUS;
        } else {
            uint16_t raw = (uint16_t)((uint16_t)data[0] << 8 | data[1]);
            out.code = (uint16_t)(raw >> 1);
            if (raw & 1u) {
                out.faults = fault_cycle(dev);
                if (out.faults == 0) {
                    out.faults = BT_RTD_FAULT_VOLTAGE; /* flagged, yet no status bit */
                }
            }
        }
    }
    (void)write_config(dev, 0); /* bias off between readings */
    if (out.faults == 0) {
        out.resistance_ohm = (double)out.code / 32768.0 * dev->r_ref;
        out.temperature_c = bt_rtd_temperature(dev->r0, out.resistance_ohm);
        if (out.temperature_c < RATED_MIN_C || out.temperature_c > RATED_MAX_C) {
            out.faults = BT_RTD_FAULT_RANGE;
        }
    }
    return out;
}
