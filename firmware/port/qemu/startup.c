/* Cortex-M0 start-up for QEMU's microbit: the vector table (the C run-time start is in
 * port/cortexm/main.c). Every fault and unexpected exception goes to one handler (board.c). */
#include <stdint.h>

extern uint32_t _estack;
void Reset_Handler(void); /* port/cortexm/main.c */
void Fault_Handler(void);
void SysTick_Handler(void);
void UART0_IRQHandler(void);

/* hands the exception frame (on the main stack: no thread uses the PSP) to hardfault_c;
 * a branch, not a call, so that its return is the exception return */
__attribute__((naked)) void Fault_Handler(void)
{
    __asm__ volatile("mrs r0, msp\n"
                     "ldr r1, =hardfault_c\n"
                     "bx r1\n"
                     ".ltorg\n");
}


__attribute__((section(".isr_vector"), used)) static void (*const vectors[48])(void) = {
    (void (*)(void))(&_estack), Reset_Handler, Fault_Handler, Fault_Handler,
    [11] = Fault_Handler, [14] = Fault_Handler, [15] = SysTick_Handler,
    [16 + 2] = UART0_IRQHandler,
};
