/* Append-only, power-loss-safe record log on the external memory.
 *
 * Layout (docs/firmware.md): the memory is split into two mirrored halves A and B.
 * Page 0 of each half holds a header (magic, geometry, epoch, CRC); the rest is an
 * array of 64-byte record slots. Record k of the current epoch lives in slot k of
 * both halves. A record is written to A, read back, then to B, read back; it is
 * committed once its A copy is durable. At most one page is ever in flux, so every
 * committed record always has an intact copy; mount repairs the other one.
 * Erase writes a new epoch into both headers (one small write each): records of an
 * older epoch are no longer valid. Mount scans at most `capacity` slots.
 */
#ifndef BT_LOG_H
#define BT_LOG_H

#include <stdbool.h>
#include <stdint.h>

#include "bt/record.h"
#include "bt/xmem.h"

typedef enum {
    BT_LOG_OK = 0,
    BT_LOG_EIO = -1,      /* the memory failed or read back different data */
    BT_LOG_FULL = -2,     /* no free slot: stop measuring */
    BT_LOG_RANGE = -3,    /* index beyond the records */
    BT_LOG_CORRUPT = -4,  /* neither copy of a record is valid (not after a mount) */
    BT_LOG_GEOMETRY = -5, /* the memory geometry cannot hold a log */
} bt_log_status;

typedef struct {
    const bt_xmem *mem;
    uint32_t epoch;
    uint32_t count;
    uint32_t capacity;
    uint32_t repaired; /* copies rewritten by the last mount */
} bt_log;

/* Capacity in records of a memory of `size` bytes with `page_size` pages. */
uint32_t bt_log_capacity(uint32_t size, uint32_t page_size);

/* Find the log (formatting an unformatted memory), repair torn copies, count records. */
bt_log_status bt_log_mount(bt_log *log, const bt_xmem *mem);

/* Append one record: epoch and seq are filled in here. */
bt_log_status bt_log_append(bt_log *log, bt_record *rec);

/* Read record `index` of the current epoch. */
bt_log_status bt_log_read(const bt_log *log, uint32_t index, bt_record *rec);

/* Read the stored bytes of record `index` (as downloaded by the PC). */
bt_log_status bt_log_read_raw(const bt_log *log, uint32_t index, uint8_t out[BT_RECORD_SIZE]);

/* Start a new epoch: the log is empty afterwards. */
bt_log_status bt_log_erase(bt_log *log);

/* CRC-32 over the stored bytes of records 0..count-1, for the whole-log check. */
bt_log_status bt_log_crc32(const bt_log *log, uint32_t *crc);

#endif
