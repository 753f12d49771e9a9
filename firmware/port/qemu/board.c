/* The bt_hal table on QEMU's `microbit` machine (nRF51822, Cortex-M0).
 *
 * PC link: UART0, which QEMU connects to `-serial pty`. Time: TIMER0 free-running at
 * 1 MHz (QEMU derives it from its virtual clock, so it does not drift when the host is
 * busy) gives millis and a software RTC; SysTick at 1 kHz only wakes the core from WFI.
 * Memories: both EEPROMs live in one host file through semihosting (the 64 KiB record
 * memory does not fit in the 16 KiB of RAM): records at 0, settings after them. The
 * measurement module is a stub inside the port, the MAX31865 the host port's model.
 * QEMU emulates no watchdog, ADC or temperature sensor: those return fixed values.
 *
 * Run: qemu-system-arm -M microbit -display none -monitor none -serial pty
 *        -kernel build/qemu/boretrace-fw-qemu.elf
 *        -semihosting-config enable=on,target=native,arg=boretrace,arg=mem.bin
 * QEMU names the pty on stdout ("char device redirected to /dev/pts/N"). */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bt/hal.h"
#include "max31865_sim.h"
#include "module_stub.h"
#include "nrf51.h"
#include "semihost.h"

#define RX_RING 256u            /* a request is at most ~110 wire bytes */
#define LOOP_LIMIT 1000000u     /* bounds every wait on a peripheral flag */
#define SETTINGS_SIZE 1024u
#define SETTINGS_PAGE 128u
#define MEM_FILE_SIZE (BT_RECORD_MEMORY_BYTES + SETTINGS_SIZE)
#define DEFAULT_MEM_FILE "boretrace-mem.bin"
#define CRASH_MAGIC 0xC0DEFA17u

/* kept across a system reset: outside every section the ELF loader restores */
typedef struct {
    uint32_t magic;
    uint32_t pc;
} crash_note;
extern crash_note _crash_note;

void SysTick_Handler(void);
void UART0_IRQHandler(void);
void hardfault_c(uint32_t *frame);

static volatile uint8_t rx_data[RX_RING];
static volatile uint32_t rx_head, rx_tail;
static uint64_t mono_us;       /* TIMER0 extended to 64 bits */
static uint32_t timer_last;
static bool rtc_valid;
static uint32_t rtc_base_s;    /* the time set by rtc_set ... */
static uint64_t rtc_base_us;   /* ... at this monotonic time */
static uint8_t boot_cause;
static uint16_t boot_detail;
static bool semihost_missing;
static int mem_handle = -1;
static module_stub stub;
static max31865_sim rtd;

/* ---- faults ---- */

/* A BKPT 0xAB without semihosting (QEMU started without -semihosting-config) returns
 * -1 from the call; any other fault notes the PC and resets, as there is no watchdog. */
void hardfault_c(uint32_t *frame)
{
    uint32_t pc = frame[6];
    if (pc < 0x40000u && (pc & 1u) == 0u && *(const volatile uint16_t *)pc == 0xBEABu) {
        semihost_missing = true;
        frame[0] = (uint32_t)-1;
        frame[6] = pc + 2u;
        return;
    }
    _crash_note.magic = CRASH_MAGIC;
    _crash_note.pc = pc;
    SCB_AIRCR = AIRCR_SYSRESETREQ;
    for (;;) {
    }
}

/* ---- time ---- */

void SysTick_Handler(void)
{
    /* only wakes the core from WFI; time comes from TIMER0 */
}

static uint64_t now_us(void)
{
    TIMER_CAPTURE3 = 1u;
    uint32_t raw = TIMER_CC3;
    mono_us += raw - timer_last; /* wraps every 71 min; the main loop reads far more often */
    timer_last = raw;
    return mono_us;
}

static uint32_t millis(void *ctx)
{
    (void)ctx;
    return (uint32_t)(now_us() / 1000u);
}

static uint32_t rtc_get(void *ctx, bool *valid)
{
    (void)ctx;
    *valid = rtc_valid;
    return rtc_base_s + (uint32_t)((now_us() - rtc_base_us) / 1000000u);
}

static int rtc_set(void *ctx, uint32_t t)
{
    (void)ctx;
    rtc_base_us = now_us();
    rtc_base_s = t;
    rtc_valid = true;
    return 0;
}

static void delay_ms(void *ctx, uint32_t ms)
{
    (void)ctx;
    uint64_t end = now_us() + (uint64_t)ms * 1000u;
    /* SysTick wakes every ms; other interrupts may wake more often, hence the margin */
    for (uint32_t i = 0; i < 16u * ms + 16u && now_us() < end; i++) {
        __asm__ volatile("wfi");
    }
}

/* ---- UART0 (PC) and the module stub ---- */

/* Drains the UART's 6-byte FIFO into the ring. With the ring full it stops taking bytes
 * and masks its interrupt: the full FIFO then holds QEMU, and the pty, back. */
void UART0_IRQHandler(void)
{
    for (uint32_t i = 0; i < RX_RING && UART_RXDRDY != 0u; i++) {
        uint32_t next = (rx_head + 1u) % RX_RING;
        if (next == rx_tail) {
            UART_INTENCLR = UART_INT_RXDRDY;
            return;
        }
        UART_RXDRDY = 0u; /* clear before reading RXD: a next byte sets it again */
        rx_data[rx_head] = (uint8_t)UART_RXD;
        rx_head = next;
    }
}

static bool rx_pending(void)
{
    return rx_head != rx_tail;
}

static void sleep_until(void *ctx, uint32_t until)
{
    bool valid;
    /* wake at least once a second to re-check the schedule, or on a byte for the core */
    for (uint32_t i = 0; i < 1000u; i++) {
        if (rx_pending() || stub_has_output(&stub, millis(ctx)) ||
            (until != 0u && rtc_get(ctx, &valid) >= until)) {
            return;
        }
        __asm__ volatile("wfi");
    }
}

static size_t uart_read(void *ctx, int port, uint8_t *buf, size_t cap)
{
    if (port == BT_UART_MODULE) {
        bool valid;
        return stub_transmit(&stub, buf, cap, millis(ctx), rtc_get(ctx, &valid));
    }
    size_t n = 0;
    while (n < cap && rx_tail != rx_head) {
        buf[n++] = rx_data[rx_tail];
        rx_tail = (rx_tail + 1u) % RX_RING;
    }
    UART_INTENSET = UART_INT_RXDRDY; /* room again: take bytes from the FIFO */
    return n;
}

static int uart_write(void *ctx, int port, const uint8_t *buf, size_t len)
{
    if (port == BT_UART_MODULE) {
        stub_receive(&stub, buf, len, millis(ctx));
        return 0;
    }
    for (size_t i = 0; i < len; i++) {
        UART_TXDRDY = 0u;
        UART_TXD = buf[i];
        uint32_t w = 0;
        while (UART_TXDRDY == 0u) { /* QEMU sets it once the pty took the byte */
            if (++w >= LOOP_LIMIT) {
                return -1;
            }
        }
    }
    return 0;
}

/* ---- memories: one host file through semihosting ---- */

typedef struct {
    uint32_t base, size, page;
} file_region;

static const file_region records_region = {0u, BT_RECORD_MEMORY_BYTES, BT_RECORD_PAGE_BYTES};
static const file_region settings_region = {BT_RECORD_MEMORY_BYTES, SETTINGS_SIZE,
                                            SETTINGS_PAGE};

static int mem_read(void *ctx, uint32_t addr, uint8_t *buf, size_t len)
{
    const file_region *r = ctx;
    if (mem_handle < 0 || addr > r->size || len > r->size - addr ||
        sh_seek(mem_handle, r->base + addr) != 0) {
        return -1;
    }
    size_t missing = sh_read(mem_handle, buf, len);
    if (missing > len) {
        return -1;
    }
    for (size_t i = len - missing; i < len; i++) {
        buf[i] = 0xFFu; /* past the end of the file: erased */
    }
    return 0;
}

static int mem_write(void *ctx, uint32_t addr, const uint8_t *buf, size_t len)
{
    const file_region *r = ctx;
    if (mem_handle < 0 || len == 0u || addr > r->size || len > r->size - addr ||
        addr / r->page != (addr + (uint32_t)len - 1u) / r->page ||
        sh_seek(mem_handle, r->base + addr) != 0) {
        return -1;
    }
    return sh_write(mem_handle, buf, len) == 0u ? 0 : -1;
}

/* The file's name is the second word of the semihosting command line
 * (`-semihosting-config enable=on,target=native,arg=boretrace,arg=FILE`). */
static void mem_open(void)
{
    char cmd[160] = {0};
    const char *name = DEFAULT_MEM_FILE;
    size_t len = sizeof DEFAULT_MEM_FILE - 1u;
    if (sh_cmdline(cmd, sizeof cmd - 1u) == 0) {
        size_t i = 0;
        while (i < sizeof cmd && cmd[i] != ' ' && cmd[i] != '\0') {
            i++;
        }
        while (i < sizeof cmd && cmd[i] == ' ') {
            i++;
        }
        size_t end = i;
        while (end < sizeof cmd && cmd[end] != ' ' && cmd[end] != '\0') {
            end++;
        }
        if (end > i) {
            name = cmd + i;
            len = end - i;
            cmd[end] = '\0'; /* end < sizeof cmd: the last byte stays 0 */
        }
    }
    if (semihost_missing) {
        return; /* the memories then fail with -1: the core reports a log fault */
    }
    mem_handle = sh_open(name, len, SH_MODE_RB_PLUS);
    if (mem_handle < 0) {
        mem_handle = sh_open(name, len, SH_MODE_WB_PLUS); /* a new, blank memory */
    }
    int32_t have = mem_handle < 0 ? -1 : sh_flen(mem_handle);
    if (have < 0 || sh_seek(mem_handle, (uint32_t)have) != 0) {
        mem_handle = -1;
        return;
    }
    /* extend a new or short file with erased bytes */
    uint8_t blank[128];
    for (size_t i = 0; i < sizeof blank; i++) {
        blank[i] = 0xFFu;
    }
    for (uint32_t at = (uint32_t)have; at < MEM_FILE_SIZE; at += sizeof blank) {
        uint32_t n = MEM_FILE_SIZE - at < sizeof blank ? MEM_FILE_SIZE - at : sizeof blank;
        if (sh_write(mem_handle, blank, n) != 0u) {
            mem_handle = -1;
            return;
        }
    }
}

/* ---- the rest ---- */

static int spi_transfer(void *ctx, const uint8_t *tx, uint8_t *rx, size_t len)
{
    (void)ctx;
    return max31865_sim_transfer(&rtd, tx, rx, len);
}

static void module_power(void *ctx, bool on)
{
    (void)ctx;
    stub_power(&stub, on);
}

static uint16_t battery_mv(void *ctx)
{
    (void)ctx;
    return 3900u;
}

static int16_t board_temp_c100(void *ctx)
{
    (void)ctx;
    return 2500;
}

static void watchdog_kick(void *ctx)
{
    (void)ctx; /* QEMU's nRF51 has no watchdog */
}

static uint8_t reset_cause(void *ctx)
{
    (void)ctx;
    return boot_cause;
}

static uint16_t reset_detail(void *ctx)
{
    (void)ctx;
    return boot_detail;
}

static const bt_xmem records = {.ctx = (void *)&records_region, .read = mem_read,
                                .write = mem_write, .size = BT_RECORD_MEMORY_BYTES,
                                .page_size = BT_RECORD_PAGE_BYTES, .keepalive = NULL};
static const bt_xmem settings = {.ctx = (void *)&settings_region, .read = mem_read,
                                 .write = mem_write, .size = SETTINGS_SIZE,
                                 .page_size = SETTINGS_PAGE, .keepalive = NULL};

static const bt_hal hal = {.rtc_get = rtc_get, .rtc_set = rtc_set, .millis = millis,
                           .delay_ms = delay_ms, .sleep_until = sleep_until,
                           .uart_read = uart_read, .uart_write = uart_write,
                           .spi_transfer = spi_transfer, .module_power = module_power,
                           .battery_mv = battery_mv, .board_temp_c100 = board_temp_c100,
                           .watchdog_kick = watchdog_kick, .reset_cause = reset_cause,
                           .reset_detail = reset_detail, .records = &records,
                           .settings = &settings};

const bt_hal *board_init(void);
const bt_hal *board_init(void)
{
    /* a fresh QEMU starts with zeroed RAM: no note means a power-on */
    if (_crash_note.magic == CRASH_MAGIC) {
        boot_cause = BT_RESET_CRASH;
        boot_detail = (uint16_t)_crash_note.pc;
    } else {
        boot_cause = BT_RESET_POWER_ON;
    }
    _crash_note.magic = 0u;
    TIMER_MODE = 0u;      /* timer */
    TIMER_BITMODE = 3u;   /* 32 bits */
    TIMER_PRESCALER = 4u; /* 16 MHz / 2^4 = 1 MHz */
    TIMER_CLEAR = 1u;
    TIMER_START = 1u;
    SYST_RVR = HCLK_HZ / 1000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = 7u; /* processor clock, interrupt, enable */
    UART_PSELTXD = 24u; /* the micro:bit's interface-chip pins */
    UART_PSELRXD = 25u;
    UART_BAUDRATE = UART_BAUD_115200;
    UART_ENABLE = UART_ENABLE_ON;
    UART_STARTTX = 1u;
    UART_STARTRX = 1u;
    UART_INTENSET = UART_INT_RXDRDY;
    NVIC_ISER = 1u << IRQ_UART0;
    max31865_sim_init(&rtd, 430.0);
    mem_open();
    return &hal;
}
