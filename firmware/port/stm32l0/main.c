/* Cortex-M entry: the same core as the simulator, on the STM32L0 board. */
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
