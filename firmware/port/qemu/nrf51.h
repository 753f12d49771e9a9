/* The few nRF51822 registers this port uses (nRF51 Series Reference Manual v3.0), as
 * QEMU's `microbit` machine emulates them: UART0, TIMER0 and the Cortex-M0 core's
 * SysTick, NVIC and SCB. */
#ifndef BT_NRF51_H
#define BT_NRF51_H

#include <stdint.h>

#define REG(addr) (*(volatile uint32_t *)(addr))

/* UART0: the PC link */
#define UART0_BASE 0x40002000u
#define UART_STARTRX REG(UART0_BASE + 0x000u)
#define UART_STARTTX REG(UART0_BASE + 0x008u)
#define UART_RXDRDY REG(UART0_BASE + 0x108u)
#define UART_TXDRDY REG(UART0_BASE + 0x11Cu)
#define UART_INTENSET REG(UART0_BASE + 0x304u)
#define UART_INTENCLR REG(UART0_BASE + 0x308u)
#define UART_ENABLE REG(UART0_BASE + 0x500u)
#define UART_PSELTXD REG(UART0_BASE + 0x50Cu)
#define UART_PSELRXD REG(UART0_BASE + 0x514u)
#define UART_RXD REG(UART0_BASE + 0x518u)
#define UART_TXD REG(UART0_BASE + 0x51Cu)
#define UART_BAUDRATE REG(UART0_BASE + 0x524u)
#define UART_INT_RXDRDY (1u << 2)
#define UART_ENABLE_ON 4u
#define UART_BAUD_115200 0x01D7E000u
#define IRQ_UART0 2u

/* TIMER0: the monotonic time base */
#define TIMER0_BASE 0x40008000u
#define TIMER_START REG(TIMER0_BASE + 0x000u)
#define TIMER_CLEAR REG(TIMER0_BASE + 0x00Cu)
#define TIMER_CAPTURE3 REG(TIMER0_BASE + 0x04Cu)
#define TIMER_MODE REG(TIMER0_BASE + 0x504u)
#define TIMER_BITMODE REG(TIMER0_BASE + 0x508u)
#define TIMER_PRESCALER REG(TIMER0_BASE + 0x510u)
#define TIMER_CC3 REG(TIMER0_BASE + 0x54Cu)

/* Cortex-M0 system registers */
#define SYST_CSR REG(0xE000E010u)
#define SYST_RVR REG(0xE000E014u)
#define SYST_CVR REG(0xE000E018u)
#define NVIC_ISER REG(0xE000E100u)
#define SCB_AIRCR REG(0xE000ED0Cu)
#define AIRCR_SYSRESETREQ (0x05FA0000u | 0x4u)

#define HCLK_HZ 16000000u

#endif
