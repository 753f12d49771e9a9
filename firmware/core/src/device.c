/* The controller's state machine: boot, schedule, module power and link, records. */
#include "bt/device.h"

#include <string.h>

#include "bt/record.h"

#define UART_CHUNK 64u
#define MAX_CHUNKS_PER_STEP 32u /* bounds the time one step spends on a flooded link */

static uint8_t tx_wire[BT_FRAME_MAX_WIRE]; /* one reply at a time: not re-entrant */

static uint32_t now_s(bt_device *dev)
{
    bool valid = false;
    uint32_t t = dev->hal->rtc_get(dev->hal->ctx, &valid);
    return valid ? t : 0u;
}

static void note_fault(bt_device *dev, uint32_t code, uint16_t detail)
{
    dev->faults |= code;
    bt_fault_entry *e = &dev->fault_log[dev->fault_count % BT_FAULT_LOG_SIZE];
    e->time = now_s(dev);
    e->code = (uint16_t)code;
    e->detail = detail;
    dev->fault_count++;
}

static void account_time(bt_device *dev)
{
    uint32_t ms = dev->hal->millis(dev->hal->ctx);
    dev->awake_ms += ms - dev->last_ms;
    dev->last_ms = ms;
    if (dev->module_on) {
        dev->module_on_ms += ms - dev->module_since_ms;
        dev->module_since_ms = ms;
    }
}

static void module_power(bt_device *dev, bool on)
{
    account_time(dev);
    if (on != dev->module_on) {
        dev->hal->module_power(dev->hal->ctx, on);
        dev->module_on = on;
        dev->module_since_ms = dev->hal->millis(dev->hal->ctx);
    }
}

void bt_device_init(bt_device *dev, const bt_hal *hal)
{
    memset(dev, 0, sizeof *dev);
    dev->hal = hal;
    dev->last_ms = hal->millis(hal->ctx);
    bt_frame_rx_init(&dev->pc_rx);
    bt_frame_rx_init(&dev->module_rx);
    hal->module_power(hal->ctx, false);
    dev->reset_cause = hal->reset_cause(hal->ctx);
    if (dev->reset_cause & BT_RESET_BROWN_OUT) {
        note_fault(dev, BT_FAULT_BROWN_OUT, 0);
    }
    if (dev->reset_cause & BT_RESET_WATCHDOG) {
        note_fault(dev, BT_FAULT_WATCHDOG, 0);
    }
    dev->log_ok = bt_log_mount(&dev->log, hal->records) == BT_LOG_OK;
    if (!dev->log_ok) {
        note_fault(dev, BT_FAULT_LOG_IO, 0);
    }
    (void)bt_settings_load(&dev->store, hal->settings, &dev->settings);
    bool valid = false;
    (void)hal->rtc_get(hal->ctx, &valid);
    dev->clock_set = valid;
    if (!valid) {
        note_fault(dev, BT_FAULT_CLOCK_LOST, dev->settings.armed);
    }
    dev->rtd = (bt_max31865){hal->ctx, hal->spi_transfer, hal->delay_ms, 430.0, 100.0, false,
                             true};
    if (bt_max31865_init(&dev->rtd) != 0) {
        note_fault(dev, BT_FAULT_RTD, BT_RTD_FAULT_BUS);
    }
    dev->last_borehole_c100 = INT16_MIN;
}

static uint32_t taken(const bt_device *dev)
{
    return dev->log.count - dev->settings.base_count;
}

uint8_t bt_device_state(const bt_device *dev)
{
    if (dev->phase != BT_PHASE_IDLE) {
        return BT_STATE_MEASURING;
    }
    if (!dev->settings.armed) {
        return BT_STATE_IDLE;
    }
    if (dev->log.count >= dev->log.capacity) {
        return BT_STATE_FULL;
    }
    uint32_t due;
    if (bt_schedule_next(&dev->settings.cfg, taken(dev), 0, &due) != 0) {
        return BT_STATE_DONE;
    }
    return BT_STATE_ARMED;
}

/* The RTC time of the next scheduled measurement (0 if none is pending). */
static uint32_t next_due(const bt_device *dev)
{
    uint32_t due = 0;
    if (!dev->settings.armed || !dev->clock_set || !dev->log_ok ||
        dev->log.count >= dev->log.capacity) {
        return 0;
    }
    uint32_t after = dev->settings.armed_at;
    if (dev->log.count > dev->settings.base_count) {
        bt_record last;
        if (bt_log_read(&dev->log, dev->log.count - 1u, &last) == BT_LOG_OK) {
            after = last.time + 1u;
        }
    }
    return bt_schedule_next(&dev->settings.cfg, taken(dev), after, &due) == 0 ? due : 0;
}

uint32_t bt_device_next_wake(const bt_device *dev)
{
    if (dev->phase != BT_PHASE_IDLE) {
        return dev->phase == BT_PHASE_WARMUP ? dev->due : 0; /* waiting on the module */
    }
    uint32_t due = next_due(dev);
    if (due == 0) {
        return 0;
    }
    uint32_t warm = dev->settings.cfg.warmup_s;
    return due > warm ? due - warm : 0;
}

static void send_module_request(bt_device *dev)
{
    uint8_t req[5] = {BT_PROTOCOL_VERSION, dev->module_seq, 0x41, 0, 0};
    bt_put_u16(req + 3, dev->settings.cfg.averaging_s);
    uint8_t wire[32];
    size_t n = bt_frame_encode(req, sizeof req, wire, sizeof wire);
    (void)dev->hal->uart_write(dev->hal->ctx, BT_UART_MODULE, wire, n);
    dev->attempts++;
    uint32_t wait_s = (uint32_t)dev->settings.cfg.averaging_s + BT_MODULE_REPLY_MARGIN_S;
    dev->deadline_ms = dev->hal->millis(dev->hal->ctx) + wait_s * 1000u;
    dev->phase = BT_PHASE_WAIT_REPLY;
}

static void start_measurement(bt_device *dev, uint32_t due, bool surface)
{
    dev->phase = BT_PHASE_WARMUP;
    dev->due = due;
    dev->surface = surface;
    dev->attempts = 0;
    dev->meas_faults = 0;
    dev->module_seq++;
    bt_frame_rx_init(&dev->module_rx);
    module_power(dev, true);
}

static int16_t borehole_temperature(bt_device *dev, uint16_t *status)
{
    bt_rtd_reading r = bt_max31865_read(&dev->rtd);
    if (r.faults != 0) {
        note_fault(dev, BT_FAULT_RTD, r.faults);
        dev->meas_faults |= (uint16_t)BT_FAULT_RTD;
        return INT16_MIN;
    }
    double t = r.temperature_c * (double)dev->settings.cfg.rtd_gain_ppm / 1e6 +
               (double)dev->settings.cfg.rtd_offset_mc / 1000.0;
    *status |= BT_REC_OK_BOREHOLE;
    return (int16_t)(t * 100.0 + (t >= 0 ? 0.5 : -0.5));
}

/* Finish a measurement: store what we have (angles or not), switch the module off. */
static void finish_measurement(bt_device *dev, const uint8_t *data, size_t len)
{
    bt_record rec;
    memset(&rec, 0, sizeof rec);
    rec.time = dev->clock_set ? now_s(dev) : 0u;
    rec.status = dev->clock_set ? BT_REC_CLOCK_SET : 0u;
    if (dev->surface) {
        rec.status |= BT_REC_SURFACE;
    }
    if (dev->attempts > 1) {
        rec.status |= BT_REC_RETRIED;
    }
    rec.attempts = dev->attempts;
    rec.duration_s = dev->settings.cfg.averaging_s;
    rec.module_temp_c100 = INT16_MIN;
    if (data != NULL && len >= 40u) {
        rec.inc_e4 = (int32_t)bt_get_u32(data + 0);
        rec.azi_e4 = (int32_t)bt_get_u32(data + 4);
        rec.tf_e4 = (int32_t)bt_get_u32(data + 8);
        rec.module_temp_c100 = (int16_t)bt_get_u16(data + 12);
        for (int k = 0; k < 6; k++) {
            uint32_t bits = bt_get_u32(data + 14 + 4 * k);
            memcpy(&rec.raw[k], &bits, sizeof bits);
        }
        rec.duration_s = bt_get_u16(data + 38);
        rec.status |= BT_REC_OK_ANGLES | BT_REC_OK_RAW;
    }
    rec.borehole_temp_c100 = borehole_temperature(dev, &rec.status);
    dev->last_borehole_c100 = rec.borehole_temp_c100;
    module_power(dev, false);
    dev->phase = BT_PHASE_IDLE;
    if (dev->hal->battery_mv(dev->hal->ctx) < BT_LOW_BATTERY_MV) {
        note_fault(dev, BT_FAULT_LOW_BATTERY, dev->hal->battery_mv(dev->hal->ctx));
        dev->meas_faults |= (uint16_t)BT_FAULT_LOW_BATTERY;
    }
    rec.faults = dev->meas_faults;
    bt_log_status st = bt_log_append(&dev->log, &rec);
    if (st == BT_LOG_FULL) {
        note_fault(dev, BT_FAULT_LOG_FULL, 0);
    } else if (st != BT_LOG_OK) {
        note_fault(dev, BT_FAULT_LOG_IO, (uint16_t)-st);
    }
}

static void on_module_frame(bt_device *dev)
{
    uint8_t payload[64];
    size_t n = 0;
    if (dev->module_rx.overflow ||
        bt_frame_decode(dev->module_rx.buf, dev->module_rx.len, payload, sizeof payload, &n) !=
            BT_FRAME_OK) {
        dev->meas_faults |= (uint16_t)BT_FAULT_MODULE_REPLY;
        return; /* wait: the deadline brings a retry */
    }
    if (dev->phase != BT_PHASE_WAIT_REPLY || n < 4u || payload[1] != dev->module_seq ||
        payload[2] != (0x41u | 0x80u)) {
        return; /* stale or unrelated */
    }
    if (payload[3] != 0 || n < 44u) {
        dev->meas_faults |= (uint16_t)BT_FAULT_MODULE_REPLY;
        note_fault(dev, BT_FAULT_MODULE_REPLY, payload[3]);
        return;
    }
    finish_measurement(dev, payload + 4, n - 4u);
}

static void serve_pc(bt_device *dev)
{
    uint8_t chunk[UART_CHUNK];
    for (uint32_t c = 0; c < MAX_CHUNKS_PER_STEP; c++) {
        size_t n = dev->hal->uart_read(dev->hal->ctx, BT_UART_PC, chunk, sizeof chunk);
        if (n == 0) {
            return;
        }
        for (size_t i = 0; i < n; i++) {
            if (!bt_frame_rx_push(&dev->pc_rx, chunk[i])) {
                continue;
            }
            uint8_t req[BT_FRAME_MAX_PAYLOAD];
            size_t len = 0;
            size_t reply = 0;
            if (!dev->pc_rx.overflow &&
                bt_frame_decode(dev->pc_rx.buf, dev->pc_rx.len, req, sizeof req, &len) ==
                    BT_FRAME_OK) {
                reply = bt_device_handle(dev, req, len);
            } else {
                const uint8_t nak[4] = {BT_PROTOCOL_VERSION, 0, 0xFF, 1};
                memcpy(dev->reply, nak, sizeof nak);
                reply = sizeof nak;
            }
            size_t w = bt_frame_encode(dev->reply, reply, tx_wire, sizeof tx_wire);
            (void)dev->hal->uart_write(dev->hal->ctx, BT_UART_PC, tx_wire, w);
        }
    }
}

static void serve_module(bt_device *dev)
{
    uint8_t chunk[UART_CHUNK];
    for (uint32_t c = 0; c < MAX_CHUNKS_PER_STEP; c++) {
        size_t n = dev->hal->uart_read(dev->hal->ctx, BT_UART_MODULE, chunk, sizeof chunk);
        if (n == 0) {
            return;
        }
        for (size_t i = 0; i < n; i++) {
            if (bt_frame_rx_push(&dev->module_rx, chunk[i])) {
                on_module_frame(dev);
            }
        }
    }
}

static void run_schedule(bt_device *dev)
{
    uint32_t now = now_s(dev);
    if (dev->phase == BT_PHASE_IDLE) {
        uint32_t wake = bt_device_next_wake(dev);
        if (wake != 0 && now >= wake) {
            start_measurement(dev, next_due(dev), false);
        }
    }
    if (dev->phase == BT_PHASE_WARMUP && now >= dev->due) {
        send_module_request(dev);
    } else if (dev->phase == BT_PHASE_WAIT_REPLY &&
               (int32_t)(dev->hal->millis(dev->hal->ctx) - dev->deadline_ms) >= 0) {
        if (dev->attempts < BT_MODULE_ATTEMPTS) {
            send_module_request(dev); /* same sequence number: the module may answer late */
        } else {
            note_fault(dev, BT_FAULT_MODULE_TIMEOUT, dev->attempts);
            dev->meas_faults |= (uint16_t)BT_FAULT_MODULE_TIMEOUT;
            finish_measurement(dev, NULL, 0); /* a record says the measurement failed */
        }
    }
}

void bt_device_step(bt_device *dev)
{
    dev->hal->watchdog_kick(dev->hal->ctx);
    serve_pc(dev);
    serve_module(dev);
    run_schedule(dev);
    account_time(dev);
    if (dev->phase == BT_PHASE_WAIT_REPLY) {
        /* until the reply deadline (a reply on the UART wakes us earlier) */
        int32_t left_ms = (int32_t)(dev->deadline_ms - dev->hal->millis(dev->hal->ctx));
        uint32_t left_s = left_ms > 0 ? ((uint32_t)left_ms + 999u) / 1000u : 0u;
        dev->hal->sleep_until(dev->hal->ctx, now_s(dev) + (left_s > 0 ? left_s : 1u));
    } else {
        dev->hal->sleep_until(dev->hal->ctx, bt_device_next_wake(dev)); /* 0: a byte */
    }
    dev->last_ms = dev->hal->millis(dev->hal->ctx); /* sleeping is not awake time */
}

void bt_device_measure_now(bt_device *dev)
{
    start_measurement(dev, now_s(dev) + dev->settings.cfg.warmup_s, true);
}

uint32_t bt_device_next_due(const bt_device *dev)
{
    return next_due(dev);
}

uint32_t bt_device_energy_j(const bt_device *dev)
{
    uint64_t uj = (uint64_t)dev->module_on_ms * BT_MODULE_POWER_MW +
                  (uint64_t)dev->awake_ms * BT_AWAKE_POWER_MW;
    return (uint32_t)(uj / 1000000u);
}

uint32_t bt_device_now(bt_device *dev)
{
    return now_s(dev);
}
