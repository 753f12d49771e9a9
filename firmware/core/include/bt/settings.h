/* Persistent settings in the on-chip EEPROM: two copies, each with a sequence number
 * and a CRC. A store overwrites the older copy, so a power cut during a store leaves
 * the previous settings intact. */
#ifndef BT_SETTINGS_H
#define BT_SETTINGS_H

#include <stdint.h>

#include "bt/config.h"
#include "bt/xmem.h"

#define BT_SETTINGS_SLOT 128u

typedef struct {
    bt_config cfg;
    uint32_t serial;      /* factory serial number */
    uint8_t armed;        /* 1 while a schedule runs */
    uint32_t base_count;  /* log record count when armed: taken = count - base */
    uint32_t armed_at;    /* clock time of arming */
    uint32_t module_on_s; /* energy account since arming: module on-time */
    uint32_t awake_s;     /* and the controller's awake time */
} bt_settings;

typedef struct {
    const bt_xmem *nvm;
    uint32_t seq; /* sequence number of the newest valid copy (0: none) */
} bt_settings_store;

/* Load the newest valid copy; with none, defaults are returned and the result is 1. */
int bt_settings_load(bt_settings_store *st, const bt_xmem *nvm, bt_settings *out);

/* Store over the older copy. Returns 0, or -1 if the write or its read-back failed. */
int bt_settings_save(bt_settings_store *st, const bt_settings *s);

#endif
