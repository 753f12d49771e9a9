/* PC protocol: request payload in, reply payload out (docs/protocol.md). */
#include <string.h>

#include "bt/crc.h"
#include "bt/device.h"
#include "bt/record.h"

enum {
    CMD_INFO = 0x01, CMD_GET_TIME, CMD_SET_TIME, CMD_GET_CONFIG, CMD_SET_CONFIG, CMD_ARM,
    CMD_DISARM, CMD_STATUS, CMD_MEASURE_NOW, CMD_READ, CMD_ERASE, CMD_LOG_CRC, CMD_FAULTS
};
enum {
    ST_OK = 0, E_FRAME = 1, E_VERSION = 2, E_UNKNOWN = 3, E_LENGTH = 4, E_CONFIG = 5,
    E_STATE = 6, E_TOKEN = 7, E_RANGE = 8, E_IO = 9, E_BUSY = 10
};
enum { WHY_CLOCK = 1, WHY_NO_SCHEDULE = 2, WHY_FULL = 3, WHY_ARMED = 4, WHY_NOT_ARMED = 5 };

#define ERASE_KEY 0x45524153u /* "ERAS" */
#define READ_MAX 15u

typedef struct {
    uint8_t *out; /* reply payload; data starts at out + 4 */
    size_t len;
} reply;

static void put8(reply *r, uint8_t v)
{
    r->out[r->len++] = v;
}

static void put16(reply *r, uint16_t v)
{
    bt_put_u16(r->out + r->len, v);
    r->len += 2;
}

static void put32(reply *r, uint32_t v)
{
    bt_put_u32(r->out + r->len, v);
    r->len += 4;
}

static uint8_t status_error(reply *r, uint8_t status, uint8_t why)
{
    r->len = 4;
    put8(r, why);
    return status;
}

static uint8_t save_settings(bt_device *dev, reply *r)
{
    if (bt_settings_save(&dev->store, &dev->settings) != 0) {
        dev->faults |= BT_FAULT_SETTINGS_IO;
        r->len = 4;
        return E_IO;
    }
    return ST_OK;
}

static uint8_t cmd_arm(bt_device *dev, reply *r)
{
    if (!dev->clock_set) {
        return status_error(r, E_STATE, WHY_CLOCK);
    }
    if (dev->settings.cfg.mode == BT_MODE_NONE) {
        return status_error(r, E_STATE, WHY_NO_SCHEDULE);
    }
    if (!dev->log_ok || dev->log.count >= dev->log.capacity) {
        return status_error(r, E_STATE, WHY_FULL);
    }
    uint32_t now = bt_device_now(dev);
    bt_cfg_reason why = bt_config_validate(&dev->settings.cfg, now);
    if (why != BT_CFG_OK) {
        return status_error(r, E_CONFIG, (uint8_t)why);
    }
    dev->settings.armed = 1;
    dev->settings.base_count = dev->log.count;
    dev->settings.armed_at = now;
    uint8_t st = save_settings(dev, r);
    if (st == ST_OK) {
        put32(r, bt_device_next_due(dev));
    } else {
        dev->settings.armed = 0;
    }
    return st;
}

static uint8_t cmd_status(bt_device *dev, reply *r)
{
    put8(r, bt_device_state(dev));
    put16(r, dev->hal->battery_mv(dev->hal->ctx));
    put32(r, dev->module_on_ms / 1000u);
    put32(r, dev->awake_ms / 1000u);
    put32(r, bt_device_energy_j(dev));
    put32(r, dev->faults);
    put16(r, (uint16_t)dev->hal->board_temp_c100(dev->hal->ctx));
    put16(r, (uint16_t)dev->last_borehole_c100);
    put32(r, bt_device_next_due(dev));
    put32(r, dev->log.count - (dev->settings.armed ? dev->settings.base_count : dev->log.count));
    put16(r, dev->fault_count);
    put8(r, dev->reset_cause);
    return ST_OK;
}

static uint8_t cmd_read(bt_device *dev, const uint8_t *arg, reply *r)
{
    uint32_t index = bt_get_u32(arg);
    uint8_t count = arg[4];
    if (count == 0 || count > READ_MAX) {
        r->len = 4;
        return E_LENGTH;
    }
    if (index >= dev->log.count) {
        r->len = 4;
        return E_RANGE;
    }
    uint32_t n = dev->log.count - index < count ? dev->log.count - index : count;
    put32(r, index);
    put8(r, (uint8_t)n);
    for (uint32_t k = 0; k < n; k++) {
        if (bt_log_read_raw(&dev->log, index + k, r->out + r->len) != BT_LOG_OK) {
            dev->faults |= BT_FAULT_LOG_IO;
            r->len = 4;
            return E_IO;
        }
        r->len += BT_RECORD_SIZE;
    }
    return ST_OK;
}

static uint8_t cmd_erase(bt_device *dev, const uint8_t *arg, reply *r)
{
    if (bt_get_u32(arg) != (dev->log.epoch ^ ERASE_KEY)) {
        return E_TOKEN;
    }
    if (dev->settings.armed) {
        return status_error(r, E_STATE, WHY_ARMED); /* a running schedule keeps its records */
    }
    if (dev->phase != BT_PHASE_IDLE) {
        return E_BUSY;
    }
    if (bt_log_erase(&dev->log) != BT_LOG_OK) {
        dev->faults |= BT_FAULT_LOG_IO;
        return E_IO;
    }
    dev->faults &= ~(uint32_t)BT_FAULT_LOG_FULL;
    put32(r, dev->log.epoch);
    return ST_OK;
}

static uint8_t dispatch(bt_device *dev, uint8_t cmd, const uint8_t *arg, size_t n, reply *r)
{
    static const uint8_t arg_len[] = {0, 0, 0, 4, 0, BT_CONFIG_SIZE, 0, 0, 0, 0, 5, 4, 0, 0};
    if (cmd == 0 || cmd > CMD_FAULTS) {
        return E_UNKNOWN;
    }
    if (n != arg_len[cmd]) {
        return E_LENGTH;
    }
    switch (cmd) {
    case CMD_INFO:
        put8(r, BT_FW_MAJOR);
        put8(r, BT_FW_MINOR);
        put8(r, BT_FW_PATCH);
        put8(r, BT_PROTOCOL_VERSION);
        put32(r, dev->settings.serial);
        put32(r, dev->log.capacity);
        put32(r, dev->log.count);
        put32(r, dev->log.epoch);
        put8(r, dev->clock_set);
        put8(r, dev->settings.armed);
        put16(r, BT_RECORD_SIZE);
        put16(r, BT_FRAME_MAX_PAYLOAD);
        return ST_OK;
    case CMD_GET_TIME: {
        bool valid = false;
        put32(r, dev->hal->rtc_get(dev->hal->ctx, &valid));
        put8(r, valid && dev->clock_set);
        return ST_OK;
    }
    case CMD_SET_TIME:
        dev->hal->rtc_set(dev->hal->ctx, bt_get_u32(arg));
        dev->clock_set = true;
        dev->faults &= ~(uint32_t)BT_FAULT_CLOCK_LOST;
        return ST_OK;
    case CMD_GET_CONFIG:
        bt_config_encode(&dev->settings.cfg, r->out + r->len);
        r->len += BT_CONFIG_SIZE;
        return ST_OK;
    case CMD_SET_CONFIG: {
        if (dev->settings.armed) {
            return status_error(r, E_STATE, WHY_ARMED);
        }
        bt_config cfg;
        if (bt_config_decode(arg, &cfg) != 0) {
            return status_error(r, E_CONFIG, BT_CFG_BAD_MODE);
        }
        bt_cfg_reason why = bt_config_validate(&cfg, dev->clock_set ? bt_device_now(dev) : 0u);
        if (why != BT_CFG_OK) {
            return status_error(r, E_CONFIG, (uint8_t)why);
        }
        bt_config old = dev->settings.cfg;
        dev->settings.cfg = cfg;
        uint8_t st = save_settings(dev, r);
        if (st != ST_OK) {
            dev->settings.cfg = old;
        }
        return st;
    }
    case CMD_ARM:
        return cmd_arm(dev, r);
    case CMD_DISARM:
        if (!dev->settings.armed) {
            return status_error(r, E_STATE, WHY_NOT_ARMED);
        }
        dev->settings.armed = 0;
        return save_settings(dev, r);
    case CMD_STATUS:
        return cmd_status(dev, r);
    case CMD_MEASURE_NOW:
        if (dev->phase != BT_PHASE_IDLE) {
            return E_BUSY;
        }
        if (!dev->log_ok || dev->log.count >= dev->log.capacity) {
            return status_error(r, E_STATE, WHY_FULL);
        }
        bt_device_measure_now(dev);
        return ST_OK;
    case CMD_READ:
        return cmd_read(dev, arg, r);
    case CMD_ERASE:
        return cmd_erase(dev, arg, r);
    case CMD_LOG_CRC: {
        uint32_t crc = 0;
        if (bt_log_crc32(&dev->log, &crc) != BT_LOG_OK) {
            return E_IO;
        }
        put32(r, dev->log.count);
        put32(r, crc);
        return ST_OK;
    }
    default: { /* CMD_FAULTS */
        uint16_t n_entries = dev->fault_count < BT_FAULT_LOG_SIZE ? dev->fault_count
                                                                  : BT_FAULT_LOG_SIZE;
        for (uint16_t k = 0; k < n_entries; k++) {
            const bt_fault_entry *e =
                &dev->fault_log[(dev->fault_count - n_entries + k) % BT_FAULT_LOG_SIZE];
            put32(r, e->time);
            put16(r, e->code);
            put16(r, e->detail);
        }
        return ST_OK;
    }
    }
}

size_t bt_device_handle(bt_device *dev, const uint8_t *req, size_t len)
{
    uint16_t key = bt_crc16(BT_CRC16_INIT, req, len);
    if (len >= 3u && dev->cache_valid && req[1] == dev->cache_seq && req[2] == dev->cache_cmd &&
        key == dev->cache_key) {
        return dev->reply_len; /* a retry: the cached reply, not a second execution */
    }
    reply r = {dev->reply, 4};
    dev->reply[0] = BT_PROTOCOL_VERSION;
    dev->reply[1] = len >= 2u ? req[1] : 0u;
    dev->reply[2] = (uint8_t)((len >= 3u ? req[2] : 0x7Fu) | 0x80u);
    uint8_t status;
    if (len < 3u) {
        status = E_LENGTH;
    } else if (req[0] != BT_PROTOCOL_VERSION) {
        status = E_VERSION;
    } else {
        status = dispatch(dev, req[2], req + 3, len - 3u, &r);
    }
    dev->reply[3] = status;
    dev->reply_len = r.len;
    dev->cache_valid = len >= 3u;
    dev->cache_seq = len >= 2u ? req[1] : 0u;
    dev->cache_cmd = len >= 3u ? req[2] : 0u;
    dev->cache_key = key;
    return r.len;
}
