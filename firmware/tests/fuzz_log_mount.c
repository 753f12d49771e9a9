/* libFuzzer: boot-time recovery from an arbitrary EEPROM image. Mount must succeed, every
 * record it reports must read back valid and in order, a second mount must agree and
 * repair nothing, and the log must still take appends. */
#include <assert.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "bt/log.h"
#include "xmem_sim.h"

static xmem_sim sim;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const bt_xmem *mem = xmem_sim_init(&sim, 4096u, 128u, 1u);
    memcpy(sim.data, data, size < 4096u ? size : 4096u);
    bt_log log;
    assert(bt_log_mount(&log, mem) == BT_LOG_OK);
    assert(log.count <= log.capacity);
    for (uint32_t k = 0; k < log.count; k++) {
        bt_record r;
        assert(bt_log_read(&log, k, &r) == BT_LOG_OK);
        assert(r.seq == k && r.epoch == log.epoch);
    }
    bt_log again;
    assert(bt_log_mount(&again, mem) == BT_LOG_OK);
    assert(again.count == log.count && again.epoch == log.epoch && again.repaired == 0);
    bt_record r;
    memset(&r, 0, sizeof r);
    bt_log_status st = bt_log_append(&again, &r);
    assert(st == BT_LOG_OK || (st == BT_LOG_FULL && again.count == again.capacity));
    return 0;
}
