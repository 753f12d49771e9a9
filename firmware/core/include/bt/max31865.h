/* MAX31865 RTD-to-digital converter over SPI: one-shot conversions with the fault
 * detection cycle. A fault is reported, never turned into a plausible temperature. */
#ifndef BT_MAX31865_H
#define BT_MAX31865_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* registers (read address; write = address | 0x80) */
#define MAX31865_REG_CONFIG 0x00u
#define MAX31865_REG_RTD_MSB 0x01u
#define MAX31865_REG_FAULT 0x07u
/* configuration bits */
#define MAX31865_VBIAS 0x80u
#define MAX31865_ONESHOT 0x20u
#define MAX31865_3WIRE 0x10u
#define MAX31865_FAULT_AUTO 0x84u /* D3:D2 = 01 with VBIAS: automatic fault detection */
#define MAX31865_FAULT_CYCLE_MASK 0x0Cu
#define MAX31865_FAULT_CLEAR 0x02u
#define MAX31865_FILTER_50HZ 0x01u

/* fault flags reported in records (the status register's bits 7..2) */
#define BT_RTD_FAULT_HIGH 0x80u       /* RTD above the high threshold (open RTD) */
#define BT_RTD_FAULT_LOW 0x40u        /* RTD below the low threshold (short) */
#define BT_RTD_FAULT_REFIN_HI 0x20u   /* REFIN- > 0.85 VBIAS */
#define BT_RTD_FAULT_REFIN_LO 0x10u   /* REFIN- < 0.85 VBIAS, FORCE- open */
#define BT_RTD_FAULT_RTDIN_LO 0x08u   /* RTDIN- < 0.85 VBIAS, FORCE- open */
#define BT_RTD_FAULT_VOLTAGE 0x04u    /* over/under voltage */
#define BT_RTD_FAULT_RANGE 0x02u      /* converted temperature outside the rated range */
#define BT_RTD_FAULT_BUS 0x01u        /* SPI failed or the chip did not answer */

typedef struct {
    void *ctx;
    /* full-duplex transfer with chip select held for the whole transfer; 0 or -1 */
    int (*transfer)(void *ctx, const uint8_t *tx, uint8_t *rx, size_t len);
    void (*delay_ms)(void *ctx, uint32_t ms);
    double r_ref;      /* reference resistor, ohm (430 for a PT100) */
    double r0;         /* RTD resistance at 0 degC */
    bool three_wire;
    bool filter_50hz;
} bt_max31865;

typedef struct {
    double temperature_c; /* valid only when faults == 0 */
    double resistance_ohm;
    uint16_t code;        /* 15-bit ADC code */
    uint8_t faults;       /* BT_RTD_FAULT_* */
} bt_rtd_reading;

/* Configure (bias off, filter, wiring) and set the fault thresholds to the full range. */
int bt_max31865_init(const bt_max31865 *dev);

/* One conversion: bias on, settle, one-shot, read; on a fault run the detection cycle,
 * read and clear the status; bias off. Rated range: -50..400 degC. */
bt_rtd_reading bt_max31865_read(const bt_max31865 *dev);

#endif
