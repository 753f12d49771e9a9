/* Tool configuration set by the PC: schedule, site and timing, PT100 correction.
 * Validation returns a reason code that the PC shows and the Python client mirrors. */
#ifndef BT_CONFIG_H
#define BT_CONFIG_H

#include <stdint.h>

#define BT_MAX_TIMES 24u
#define BT_CONFIG_SIZE 96u /* encoded bytes */
#define BT_MIN_GAP_MARGIN_S 5u /* slack between one measurement's end and the next warm-up */

typedef enum { BT_MODE_NONE = 0, BT_MODE_CONTINUOUS = 1, BT_MODE_TIMED = 2 } bt_mode;

typedef enum {
    BT_CFG_OK = 0,
    BT_CFG_BAD_MODE = 1,
    BT_CFG_BAD_TIMING = 2,          /* warm-up or averaging time zero or over an hour */
    BT_CFG_INTERVAL_TOO_SHORT = 3,  /* interval < warm-up + averaging + margin */
    BT_CFG_FIRST_IN_PAST = 4,       /* first measurement not after the current time */
    BT_CFG_BAD_COUNT = 5,           /* count zero */
    BT_CFG_NO_TIMES = 6,            /* timed mode without times */
    BT_CFG_TOO_MANY_TIMES = 7,
    BT_CFG_TIME_OUT_OF_DAY = 8,     /* minute of day >= 1440 */
    BT_CFG_TIMES_UNORDERED = 9,     /* duplicated or not increasing */
    BT_CFG_TIMES_TOO_CLOSE = 10,    /* two times closer than warm-up + averaging + margin */
    BT_CFG_BAD_SITE = 11,           /* latitude, longitude or altitude out of range */
    BT_CFG_BAD_RTD = 12,            /* PT100 gain out of 0.9..1.1 or offset beyond 50 degC */
    BT_CFG_BEYOND_CLOCK = 13,       /* the last measurement lies beyond the clock's range */
} bt_cfg_reason;

#define BT_RTD_OFFSET_MAX_MC 50000 /* largest PT100 offset correction, milli-degC */
/* The last moment a schedule may reach: the clock is u32 seconds, and a measurement at
 * the last station still needs its averaging and the module's retries after it. */
#define BT_CLOCK_MAX_S 0xFFFFFFFFu
#define BT_STATION_SLACK_S 14400u

typedef struct {
    uint8_t mode;            /* bt_mode */
    uint8_t n_times;         /* timed: number of times used */
    uint16_t count;          /* continuous: number of measurements */
    uint32_t first_time;     /* continuous: first measurement, s since 1970 UTC */
    uint32_t interval_s;     /* continuous */
    uint16_t times_min[BT_MAX_TIMES]; /* timed: minutes of the UTC day, increasing */
    int32_t latitude_e6;     /* degrees x 1e6 */
    int32_t longitude_e6;
    int32_t altitude_cm;
    uint16_t warmup_s;       /* module power-on before a measurement */
    uint16_t averaging_s;    /* module averaging time */
    int32_t rtd_offset_mc;   /* PT100 correction: T = gain * T_raw + offset, milli-degC */
    int32_t rtd_gain_ppm;    /* 1 000 000 = 1 */
} bt_config;

/* The configuration of a new tool: no schedule, 60 s warm-up, 60 s averaging. */
void bt_config_default(bt_config *cfg);

/* Check a configuration against the rules above; `now` is the current clock time. */
bt_cfg_reason bt_config_validate(const bt_config *cfg, uint32_t now);

void bt_config_encode(const bt_config *cfg, uint8_t out[BT_CONFIG_SIZE]);
/* Returns 0, or -1 for an unknown mode; the other rules are bt_config_validate's. */
int bt_config_decode(const uint8_t in[BT_CONFIG_SIZE], bt_config *cfg);

/* The schedule as a clock: stations are due at fixed times (continuous: first + k *
 * interval, k < count; timed: each time of every UTC day). All in 64-bit arithmetic.
 * bt_schedule_next: the first station strictly after `after`; returns 0 and sets *due,
 * or -1 when there is none (complete, or an empty schedule). */
int bt_schedule_next(const bt_config *cfg, uint32_t after, uint32_t *due);

/* Stations strictly after `after` and at or before `until`: how many (saturating at
 * 0xFFFF) and the time of the last one (unchanged when none). */
uint16_t bt_schedule_count(const bt_config *cfg, uint32_t after, uint32_t until, uint32_t *last);

#endif
