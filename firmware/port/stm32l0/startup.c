/* Cortex-M0+ start-up: vector table, .data/.bss initialisation, then main(). */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void);
void USART1_IRQHandler(void);
void USART2_IRQHandler(void);

void Default_Handler(void)
{
    for (;;) {
        /* an unexpected interrupt: let the watchdog reset the board */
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
    (void)main();
    for (;;) {
    }
}

__attribute__((section(".isr_vector"), used)) static void (*const vectors[48])(void) = {
    (void (*)(void))(&_estack), Reset_Handler, Default_Handler, Default_Handler,
    [11] = Default_Handler, [14] = Default_Handler, [15] = SysTick_Handler,
    [16 + 27] = USART1_IRQHandler, [16 + 28] = USART2_IRQHandler,
};
