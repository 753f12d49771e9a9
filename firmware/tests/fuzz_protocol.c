/* libFuzzer: arbitrary bytes on the PC link, through the frame receiver and decoder
 * into the dispatcher. Every reply must be a valid frame; nothing may crash, hang or
 * touch memory it should not (ASan/UBSan). */
#include <assert.h>
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "bt/device.h"

static board brd;
static bt_device dev;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int booted;
    if (!booted) {
        board_init(&brd, 1800000000000ull, 1u);
        booted = 1;
    }
    board_reboot(&brd, true, BT_RESET_POWER_ON);
    bt_device_init(&dev, &brd.hal);
    /* the frame decoder directly */
    uint8_t payload[BT_FRAME_MAX_PAYLOAD];
    size_t n = 0;
    (void)bt_frame_decode(data, size, payload, sizeof payload, &n);
    if (size > 0 && (data[0] & 1u)) {
        /* structured: length-prefixed payloads, framed with a correct CRC, so that the
         * dispatcher itself is explored and not just the CRC check */
        size_t at = 1;
        for (int frames = 0; frames < 16 && at < size; frames++) {
            size_t len = data[at++] % 128u;
            if (len > size - at) {
                len = size - at;
            }
            static uint8_t wire[BT_FRAME_MAX_WIRE];
            size_t w = bt_frame_encode(data + at, len, wire, sizeof wire);
            board_queue_put(&brd.pc_in, wire, w);
            at += len;
            bt_device_step(&dev);
        }
    } else {
        /* raw bytes on the link, in two halves so that frames straddle reads */
        size_t half = size / 2;
        board_queue_put(&brd.pc_in, data, half);
        bt_device_step(&dev);
        board_queue_put(&brd.pc_in, data + half, size - half);
    }
    for (int i = 0; i < 4; i++) {
        bt_device_step(&dev);
    }
    bt_frame_rx rx;
    bt_frame_rx_init(&rx);
    uint8_t c;
    while (board_queue_get(&brd.pc_out, &c, 1) == 1) {
        if (bt_frame_rx_push(&rx, c)) {
            assert(!rx.overflow);
            assert(bt_frame_decode(rx.buf, rx.len, payload, sizeof payload, &n) == BT_FRAME_OK);
            assert(n >= 4 && payload[0] == 1);
        }
    }
    assert(dev.log.count <= dev.log.capacity);
    return 0;
}
