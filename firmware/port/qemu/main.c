/* Cortex-M entry: the same core as the simulator, on QEMU's microbit machine. */
#include "bt/device.h"

const bt_hal *board_init(void);

static bt_device dev;

int main(void)
{
    bt_device_init(&dev, board_init());
    for (;;) {
        bt_device_step(&dev);
    }
}
