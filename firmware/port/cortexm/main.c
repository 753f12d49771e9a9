/* Cortex-M entry, shared by every Cortex-M port: the C run-time start (copy .data, clear
 * .bss; the symbols come from the port's linker script), then the same core as the
 * simulator on the port's board (board_init fills in the HAL). */
#include <stdint.h>

#include "bt/device.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
const bt_hal *board_init(void);
void Reset_Handler(void);

static bt_device dev;

static void run(void)
{
    bt_device_init(&dev, board_init());
    for (;;) {
        bt_device_step(&dev);
    }
}

void Reset_Handler(void)
{
    uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0;
    }
    run();
}
