/* The controller: state, the measurement state machine, and the PC protocol.
 * bt_device_step() is the whole main loop body; it never blocks for long (except the
 * PT100 conversion, ~80 ms) and every loop in it is bounded. */
#ifndef BT_DEVICE_H
#define BT_DEVICE_H

#include <stdbool.h>
#include <stdint.h>

#include "bt/frame.h"
#include "bt/hal.h"
#include "bt/log.h"
#include "bt/max31865.h"
#include "bt/settings.h"

#define BT_FW_MAJOR 1
#define BT_FW_MINOR 0
#define BT_FW_PATCH 0
#define BT_PROTOCOL_VERSION 1

#define BT_MODULE_ATTEMPTS 3
#define BT_MODULE_REPLY_MARGIN_S 10u
#define BT_FAULT_LOG_SIZE 16
#define BT_LOW_BATTERY_MV 3300u

/* power budget (build parameters; docs/firmware.md) */
#ifndef BT_MODULE_POWER_MW
#define BT_MODULE_POWER_MW 6000u /* three FOGs, accelerometers and their electronics */
#endif
#ifndef BT_AWAKE_POWER_MW
#define BT_AWAKE_POWER_MW 30u
#endif

/* controller states reported by STATUS */
enum { BT_STATE_IDLE = 0, BT_STATE_ARMED = 1, BT_STATE_MEASURING = 2, BT_STATE_DONE = 3,
       BT_STATE_FULL = 4 };

/* fault flags */
#define BT_FAULT_MODULE_TIMEOUT 0x0001u
#define BT_FAULT_MODULE_REPLY 0x0002u
#define BT_FAULT_RTD 0x0004u
#define BT_FAULT_LOG_IO 0x0008u
#define BT_FAULT_LOG_FULL 0x0010u
#define BT_FAULT_CLOCK_LOST 0x0020u
#define BT_FAULT_BROWN_OUT 0x0040u
#define BT_FAULT_WATCHDOG 0x0080u
#define BT_FAULT_LOW_BATTERY 0x0100u
#define BT_FAULT_SETTINGS_IO 0x0200u

typedef struct {
    uint32_t time;
    uint16_t code;   /* one BT_FAULT_* flag */
    uint16_t detail;
} bt_fault_entry;

typedef enum { BT_PHASE_IDLE = 0, BT_PHASE_WARMUP, BT_PHASE_WAIT_REPLY } bt_phase;

typedef struct {
    const bt_hal *hal;
    bt_log log;
    bool log_ok;
    bt_settings_store store;
    bt_settings settings;
    bool clock_set;
    uint32_t faults;
    bt_fault_entry fault_log[BT_FAULT_LOG_SIZE];
    uint16_t fault_count;
    uint8_t reset_cause;
    /* measurement in progress */
    bt_phase phase;
    bool surface;       /* a MEASURE NOW check, outside the schedule */
    uint32_t due;       /* RTC time the measurement is for */
    uint32_t deadline_ms;
    uint8_t attempts;
    uint8_t module_seq;
    uint16_t meas_faults;
    /* energy account */
    uint32_t module_on_ms, awake_ms, last_ms, module_since_ms;
    bool module_on;
    int16_t last_borehole_c100;
    /* links */
    bt_frame_rx pc_rx, module_rx;
    uint8_t reply[BT_FRAME_MAX_PAYLOAD];
    size_t reply_len;
    bool cache_valid;
    uint8_t cache_seq, cache_cmd;
    uint16_t cache_key; /* CRC-16 of the whole cached request */
    bt_max31865 rtd;
} bt_device;

/* Boot: mount the log, load settings, note the reset cause and the clock state. */
void bt_device_init(bt_device *dev, const bt_hal *hal);

/* One pass of the main loop: serve the PC link, the module link and the schedule; sleep
 * when there is nothing to do. */
void bt_device_step(bt_device *dev);

/* Handle one request payload; returns the reply payload length (in dev->reply). */
size_t bt_device_handle(bt_device *dev, const uint8_t *req, size_t len);

/* The time of the next thing the device will do by itself, for sleeping (0: none). */
uint32_t bt_device_next_wake(const bt_device *dev);

/* STATUS state. */
uint8_t bt_device_state(const bt_device *dev);

/* Start a surface check (MEASURE NOW): warm-up, one measurement, a record. */
void bt_device_measure_now(bt_device *dev);

/* Next scheduled measurement time (0: none), energy used (J), clock time (0 if lost). */
uint32_t bt_device_next_due(const bt_device *dev);
uint32_t bt_device_energy_j(const bt_device *dev);
uint32_t bt_device_now(bt_device *dev);

#endif
