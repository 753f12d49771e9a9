/* HAL view of the external record memory (EEPROM/flash): byte reads, page writes.
 * A write never crosses a page boundary. A power cut during a write may leave the
 * whole page being written in any state; other pages are untouched. */
#ifndef BT_XMEM_H
#define BT_XMEM_H

#include <stddef.h>
#include <stdint.h>

typedef struct bt_xmem {
    void *ctx;
    int (*read)(void *ctx, uint32_t addr, uint8_t *buf, size_t len);        /* 0 or -1 */
    int (*write)(void *ctx, uint32_t addr, const uint8_t *buf, size_t len); /* 0 or -1 */
    uint32_t size;      /* bytes */
    uint32_t page_size; /* bytes, a multiple of BT_RECORD_SIZE */
} bt_xmem;

#endif
