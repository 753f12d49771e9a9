/* HAL view of the external record memory (EEPROM/flash): byte reads, page writes.
 * A write never crosses a page boundary. A power cut during a write may leave the
 * whole page being written in any state; other pages are untouched. read and write
 * return -1 for a bus or device error (a NACK that acknowledge polling did not clear,
 * a timeout); a write that returns 0 may still not have taken, which the log finds by
 * reading back. */
#ifndef BT_XMEM_H
#define BT_XMEM_H

#include <stddef.h>
#include <stdint.h>

/* Geometry of the record memory, a build parameter (cmake -DBT_RECORD_MEMORY_BYTES=...).
 * The paper's part: 512 Kbit = 64 KiB with 128-byte pages, which holds 510 records. */
#ifndef BT_RECORD_MEMORY_BYTES
#define BT_RECORD_MEMORY_BYTES 65536u
#endif
#ifndef BT_RECORD_PAGE_BYTES
#define BT_RECORD_PAGE_BYTES 128u
#endif

typedef struct bt_xmem {
    void *ctx;
    int (*read)(void *ctx, uint32_t addr, uint8_t *buf, size_t len);        /* 0 or -1 */
    int (*write)(void *ctx, uint32_t addr, const uint8_t *buf, size_t len); /* 0 or -1 */
    uint32_t size;      /* bytes */
    uint32_t page_size; /* bytes, a multiple of BT_RECORD_SIZE */
    /* called between slots during long scans (mount), so that a port can kick its
     * watchdog; may be NULL */
    void (*keepalive)(void *ctx);
} bt_xmem;

#endif
