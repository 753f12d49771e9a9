/* Append-only, power-loss-safe record log on the external memory.
 *
 * The on-disk format and the rules are docs/log-format.md. In short: the memory is split
 * into two mirrored halves A and B; page 0 of each holds a header (magic, format version,
 * geometry, epoch, CRC), the rest is an array of 64-byte slots. Records of the current
 * epoch go to increasing slots, each to A (read back) then to B (read back); record k
 * carries seq k and sits in a slot at or after k. A record is committed once its A copy
 * is durable. A seq number is never given to two records: after an append that failed,
 * the slots tried are read again, and a seq whose copy may be there is used up. Mount
 * indexes every slot by seq (two blocks with one seq: the same bytes are one record's
 * two homes, different bytes are decided by their copies, never by the first slot);
 * seq numbers that no slot holds are damaged records (both copies lost), kept in the
 * index and reported as such. No page is written while a tear of it could take a
 * record's only good copy or turn an unused slot into a damaged record. Erase starts a
 * new epoch. Every loop is bounded by the slot count.
 */
#ifndef BT_LOG_H
#define BT_LOG_H

#include <stdbool.h>
#include <stdint.h>

#include "bt/record.h"
#include "bt/xmem.h"

/* The most slots any build's record memory can have (the slot table is sized for it). */
#define BT_LOG_MAX_SLOTS ((BT_RECORD_MEMORY_BYTES / 2u - BT_RECORD_PAGE_BYTES) / BT_RECORD_SIZE)
#define BT_LOG_READ_TRIES 3u  /* a read that fails is tried this often before it counts */
#define BT_LOG_SLOT_TRIES 4u  /* slots an append tries (retiring bad ones) before EIO */
#define BT_LOG_NO_SLOT 0xFFFFu /* slot table entry of a damaged record */
#define BT_LOG_MARKER_SEQ 0xFFFFFFFFu /* seq of the erase marker */
/* The on-disk format (header field `version`): docs/log-format.md. A memory whose headers
 * carry another version is read as one with both headers damaged. */
#define BT_LOG_FORMAT_VERSION 2u

typedef enum {
    BT_LOG_OK = 0,
    BT_LOG_DAMAGED = 1,   /* read: the record is damaged; a placeholder was returned */
    BT_LOG_EIO = -1,      /* the memory failed (reads after retries, or every slot tried) */
    BT_LOG_FULL = -2,     /* no free slot: stop measuring */
    BT_LOG_RANGE = -3,    /* index beyond the records */
    BT_LOG_GEOMETRY = -5, /* the memory geometry cannot hold a log */
} bt_log_status;

typedef struct {
    const bt_xmem *mem;
    uint32_t epoch;
    uint32_t count;     /* records of this epoch, damaged ones included */
    uint32_t capacity;  /* slots */
    uint32_t next_slot; /* where the next append goes */
    uint32_t end_slot;  /* one past the last slot in use (records, damaged, second homes) */
    uint32_t damaged;   /* records reported damaged */
    uint32_t repaired;  /* copies rewritten by the last mount */
    uint32_t unrepaired; /* copies the last mount could not rewrite */
    uint32_t retired;   /* slots skipped by appends since mount (failed write-verify) */
    uint32_t single;    /* records appended with only one good copy since mount */
    uint32_t read_errors; /* reads that failed every try, since mount */
    bool remount;       /* an erase ended unknown: the next append mounts again first */
    uint16_t slot_of[BT_LOG_MAX_SLOTS]; /* record index -> slot, or BT_LOG_NO_SLOT */
    uint8_t twin[(BT_LOG_MAX_SLOTS + 7u) / 8u]; /* bit k: record k has a second home */
} bt_log;

/* Capacity in slots of a memory of `size` bytes with `page_size` pages. */
uint32_t bt_log_capacity(uint32_t size, uint32_t page_size);

/* Find the log (formatting an unformatted memory), repair single bad copies, index the
 * records. EIO only when neither header can be read at all. */
bt_log_status bt_log_mount(bt_log *log, const bt_xmem *mem);

/* Append one record: epoch and seq are filled in here. */
bt_log_status bt_log_append(bt_log *log, bt_record *rec);

/* Read record `index`: OK, DAMAGED (rec is the placeholder), RANGE or EIO. */
bt_log_status bt_log_read(const bt_log *log, uint32_t index, bt_record *rec);

/* The bytes of record `index` as the PC downloads them (a placeholder when damaged). */
bt_log_status bt_log_read_raw(const bt_log *log, uint32_t index, uint8_t out[BT_RECORD_SIZE]);

/* Start a new epoch: the log is empty afterwards. */
bt_log_status bt_log_erase(bt_log *log);

/* CRC-32 over the downloaded bytes of records 0..count-1, for the whole-log check. */
bt_log_status bt_log_crc32(const bt_log *log, uint32_t *crc);

/* True when no further record fits. */
bool bt_log_full(const bt_log *log);

/* The placeholder the log returns for a damaged record. */
void bt_log_placeholder(uint32_t epoch, uint32_t seq, bt_record *rec);

#endif
