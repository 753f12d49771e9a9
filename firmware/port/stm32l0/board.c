/* STM32L073 board support: the bt_hal table on bare registers.
 *
 * Pins: USART1 PA9/PA10 (PC link), USART2 PA2/PA3 (module link), SPI1 PA5/PA6/PA7 with
 * chip select PA4 (MAX31865), I2C1 PB8/PB9 (AT24C512 record EEPROM at 0x50), module
 * power switch PB0, battery divider (1:2) on PA0 / ADC channel 0. Clock: HSI16.
 * Sleep is the core's Sleep mode (WFI) woken by SysTick and the UARTs; STOP mode with an
 * RTC alarm is not implemented yet (docs/firmware.md). */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bt/hal.h"
#include "stm32l0.h"

#define RX_RING 1024u
#define EEPROM_I2C_ADDR 0x50u
#define EEPROM_SIZE BT_RECORD_MEMORY_BYTES
#define EEPROM_PAGE BT_RECORD_PAGE_BYTES
#define LOOP_LIMIT 200000u /* bounds every wait on a peripheral flag */

typedef struct {
    volatile uint8_t data[RX_RING];
    volatile uint32_t head, tail;
} ring;

static volatile uint32_t ticks_ms;
static ring rx_pc, rx_module;

void SysTick_Handler(void);
void USART1_IRQHandler(void);
void USART2_IRQHandler(void);

void SysTick_Handler(void)
{
    ticks_ms++;
}

static void ring_push(ring *r, uint8_t b)
{
    uint32_t next = (r->head + 1u) % RX_RING;
    if (next != r->tail) { /* a full ring drops the byte; the frame CRC catches it */
        r->data[r->head] = b;
        r->head = next;
    }
}

void USART1_IRQHandler(void)
{
    ring_push(&rx_pc, (uint8_t)USART_RDR(USART1_BASE));
    USART_ICR(USART1_BASE) = 0x8u; /* clear overrun */
}

void USART2_IRQHandler(void)
{
    ring_push(&rx_module, (uint8_t)USART_RDR(USART2_BASE));
    USART_ICR(USART2_BASE) = 0x8u;
}

static bool wait_set(volatile uint32_t *reg, uint32_t mask)
{
    for (uint32_t i = 0; i < LOOP_LIMIT; i++) {
        if (*reg & mask) {
            return true;
        }
    }
    return false;
}

static void pin_mode(uint32_t port, uint32_t pin, uint32_t mode, uint32_t af)
{
    GPIO_MODER(port) = (GPIO_MODER(port) & ~(3u << (2u * pin))) | (mode << (2u * pin));
    if (mode == 2u) {
        volatile uint32_t *afr = pin < 8u ? &GPIO_AFRL(port) : &GPIO_AFRH(port);
        uint32_t shift = 4u * (pin % 8u);
        *afr = (*afr & ~(0xFu << shift)) | (af << shift);
    }
}

/* ---- time ---- */

static uint32_t bcd(uint32_t v)
{
    return (v >> 4) * 10u + (v & 0xFu);
}

static uint32_t to_bcd(uint32_t v)
{
    return ((v / 10u) << 4) | (v % 10u);
}

/* days since 1970-01-01 of a civil date (H. Hinnant's algorithm) */
static uint32_t days_from_civil(uint32_t y, uint32_t m, uint32_t d)
{
    y -= m <= 2u;
    uint32_t era = y / 400u;
    uint32_t yoe = y - era * 400u;
    uint32_t doy = (153u * (m + (m > 2u ? (uint32_t)-3 : 9u)) + 2u) / 5u + d - 1u;
    uint32_t doe = yoe * 365u + yoe / 4u - yoe / 100u + doy;
    return era * 146097u + doe - 719468u;
}

static void civil_from_days(uint32_t z, uint32_t *y, uint32_t *m, uint32_t *d)
{
    z += 719468u;
    uint32_t era = z / 146097u;
    uint32_t doe = z - era * 146097u;
    uint32_t yoe = (doe - doe / 1460u + doe / 36524u - doe / 146096u) / 365u;
    uint32_t doy = doe - (365u * yoe + yoe / 4u - yoe / 100u);
    uint32_t mp = (5u * doy + 2u) / 153u;
    *d = doy - (153u * mp + 2u) / 5u + 1u;
    *m = mp < 10u ? mp + 3u : mp - 9u;
    *y = yoe + era * 400u + (*m <= 2u);
}

static uint32_t rtc_get(void *ctx, bool *valid)
{
    (void)ctx;
    *valid = (RTC_ISR & (1u << 4)) != 0; /* INITS: the calendar was set since power-up */
    uint32_t tr = RTC_TR, dr = RTC_DR;
    uint32_t y = 2000u + bcd((dr >> 16) & 0xFFu), mo = bcd((dr >> 8) & 0x1Fu), d = bcd(dr & 0x3Fu);
    uint32_t h = bcd((tr >> 16) & 0x3Fu), mi = bcd((tr >> 8) & 0x7Fu), s = bcd(tr & 0x7Fu);
    return days_from_civil(y, mo, d) * 86400u + h * 3600u + mi * 60u + s;
}

static void rtc_set(void *ctx, uint32_t t)
{
    (void)ctx;
    uint32_t y, mo, d;
    civil_from_days(t / 86400u, &y, &mo, &d);
    uint32_t sod = t % 86400u;
    RTC_WPR = 0xCAu;
    RTC_WPR = 0x53u;
    RTC_ISR |= 1u << 7; /* INIT */
    (void)wait_set(&RTC_ISR, 1u << 6);
    RTC_TR = to_bcd(sod / 3600u) << 16 | to_bcd(sod / 60u % 60u) << 8 | to_bcd(sod % 60u);
    RTC_DR = to_bcd(y - 2000u) << 16 | to_bcd(mo) << 8 | to_bcd(d);
    RTC_ISR &= ~(1u << 7);
    RTC_WPR = 0xFFu;
}

static uint32_t millis(void *ctx)
{
    (void)ctx;
    return ticks_ms;
}

static void delay_ms(void *ctx, uint32_t ms)
{
    (void)ctx;
    uint32_t start = ticks_ms;
    while (ticks_ms - start < ms) {
        __asm volatile("wfi");
    }
}

static void sleep_until(void *ctx, uint32_t until)
{
    bool valid;
    /* wake at least once a second to re-check the schedule, or on a received byte */
    for (uint32_t i = 0; i < 1000u; i++) {
        if (rx_pc.head != rx_pc.tail || rx_module.head != rx_module.tail ||
            (until != 0 && rtc_get(ctx, &valid) >= until)) {
            return;
        }
        __asm volatile("wfi");
    }
}

/* ---- UARTs ---- */

static size_t uart_read(void *ctx, int port, uint8_t *buf, size_t cap)
{
    (void)ctx;
    ring *r = port == BT_UART_PC ? &rx_pc : &rx_module;
    size_t n = 0;
    while (n < cap && r->tail != r->head) {
        buf[n++] = r->data[r->tail];
        r->tail = (r->tail + 1u) % RX_RING;
    }
    return n;
}

static int uart_write(void *ctx, int port, const uint8_t *buf, size_t len)
{
    (void)ctx;
    uint32_t base = port == BT_UART_PC ? USART1_BASE : USART2_BASE;
    for (size_t i = 0; i < len; i++) {
        if (!wait_set(&USART_ISR(base), 1u << 7)) { /* TXE */
            return -1;
        }
        USART_TDR(base) = buf[i];
    }
    return 0;
}

/* ---- SPI (MAX31865, mode 1) ---- */

static int spi_transfer(void *ctx, const uint8_t *tx, uint8_t *rx, size_t len)
{
    (void)ctx;
    int rc = 0;
    GPIO_BSRR(GPIOA_BASE) = 1u << (16u + 4u); /* CS low */
    for (size_t i = 0; i < len && rc == 0; i++) {
        if (!wait_set(&SPI_SR, 1u << 1)) {
            rc = -1;
            break;
        }
        SPI_DR = tx[i];
        if (!wait_set(&SPI_SR, 1u << 0)) {
            rc = -1;
            break;
        }
        rx[i] = SPI_DR;
    }
    GPIO_BSRR(GPIOA_BASE) = 1u << 4; /* CS high */
    return rc;
}

/* ---- I2C record EEPROM (AT24C512: 16-bit address, 128-byte pages) ---- */

static int i2c_transfer(const uint8_t *out, size_t n_out, uint8_t *in, size_t n_in)
{
    I2C_ICR = 0x3F38u;
    I2C_CR2 = EEPROM_I2C_ADDR << 1 | (uint32_t)n_out << 16 | (n_in ? 0u : 1u << 25) | 1u << 13;
    for (size_t i = 0; i < n_out; i++) {
        if (!wait_set(&I2C_ISR, 1u << 1 | 1u << 4) || (I2C_ISR & (1u << 4))) { /* TXIS / NACK */
            return -1;
        }
        I2C_TXDR = out[i];
    }
    if (n_in) {
        if (!wait_set(&I2C_ISR, 1u << 6)) { /* TC */
            return -1;
        }
        I2C_CR2 = EEPROM_I2C_ADDR << 1 | 1u << 10 | (uint32_t)n_in << 16 | 1u << 25 | 1u << 13;
        for (size_t i = 0; i < n_in; i++) {
            if (!wait_set(&I2C_ISR, 1u << 2)) { /* RXNE */
                return -1;
            }
            in[i] = (uint8_t)I2C_RXDR;
        }
    }
    return wait_set(&I2C_ISR, 1u << 5) ? 0 : -1; /* STOPF */
}

static int xmem_read(void *ctx, uint32_t addr, uint8_t *buf, size_t len)
{
    (void)ctx;
    /* reads of up to 255 bytes per transfer (NBYTES is 8 bits) */
    while (len > 0) {
        size_t n = len > 255u ? 255u : len;
        uint8_t a[2] = {(uint8_t)(addr >> 8), (uint8_t)addr};
        if (i2c_transfer(a, 2, buf, n) != 0) {
            return -1;
        }
        addr += (uint32_t)n;
        buf += n;
        len -= n;
    }
    return 0;
}

static int xmem_write(void *ctx, uint32_t addr, const uint8_t *buf, size_t len)
{
    (void)ctx;
    uint8_t frame[2 + EEPROM_PAGE];
    if (len == 0 || len > EEPROM_PAGE || addr / EEPROM_PAGE != (addr + len - 1u) / EEPROM_PAGE) {
        return -1;
    }
    frame[0] = (uint8_t)(addr >> 8);
    frame[1] = (uint8_t)addr;
    for (size_t i = 0; i < len; i++) {
        frame[2 + i] = buf[i];
    }
    if (i2c_transfer(frame, len + 2u, NULL, 0) != 0) {
        return -1;
    }
    for (uint32_t i = 0; i < 20u; i++) { /* acknowledge polling: the write takes <= 5 ms */
        if (i2c_transfer(frame, 0, NULL, 0) == 0) {
            return 0;
        }
        delay_ms(NULL, 1);
    }
    return -1;
}

/* ---- on-chip data EEPROM (settings): word programming ---- */

static int nvm_read(void *ctx, uint32_t addr, uint8_t *buf, size_t len)
{
    (void)ctx;
    if (addr + len > DATA_EEPROM_SIZE) {
        return -1;
    }
    for (size_t i = 0; i < len; i++) {
        buf[i] = *(volatile uint8_t *)(DATA_EEPROM_BASE + addr + i);
    }
    return 0;
}

static int nvm_write(void *ctx, uint32_t addr, const uint8_t *buf, size_t len)
{
    (void)ctx;
    if (addr + len > DATA_EEPROM_SIZE) {
        return -1;
    }
    FLASH_PEKEYR = 0x89ABCDEFu;
    FLASH_PEKEYR = 0x02030405u;
    int rc = 0;
    for (size_t i = 0; i < len && rc == 0; i++) {
        *(volatile uint8_t *)(DATA_EEPROM_BASE + addr + i) = buf[i];
        for (uint32_t w = 0; w < LOOP_LIMIT && (FLASH_SR & 1u); w++) { /* BSY */
        }
        rc = (FLASH_SR & 0x3F00u) ? -1 : 0;
    }
    FLASH_PECR |= 1u; /* PELOCK */
    return rc;
}

/* ---- the rest ---- */

static void module_power(void *ctx, bool on)
{
    (void)ctx;
    GPIO_BSRR(GPIOB_BASE) = on ? 1u : 1u << 16;
}

static uint16_t battery_mv(void *ctx)
{
    (void)ctx;
    ADC_CHSELR = 1u;
    ADC_CR |= 1u << 2; /* ADSTART */
    if (!wait_set(&ADC_ISR, 1u << 2)) {
        return 0;
    }
    return (uint16_t)((ADC_DR & 0xFFFu) * 3300u * 2u / 4095u);
}

static int16_t board_temp_c100(void *ctx)
{
    (void)ctx;
    return 2500; /* the MCU's sensor is not calibrated on this board revision */
}

static void watchdog_kick(void *ctx)
{
    (void)ctx;
    IWDG_KR = 0xAAAAu;
}

static uint8_t reset_cause(void *ctx)
{
    (void)ctx;
    uint32_t csr = RCC_CSR;
    RCC_CSR |= 1u << 23; /* RMVF: clear for next time */
    uint8_t cause = 0;
    if (csr & (1u << 29)) {
        cause |= BT_RESET_WATCHDOG;
    }
    if (csr & (1u << 27)) {
        cause |= BT_RESET_POWER_ON;
    }
    if (csr & (1u << 28)) {
        cause |= BT_RESET_SOFTWARE;
    }
    if (csr & (1u << 26)) { /* PINRSTF with PORRSTF clear: the supervisor pulled reset */
        cause |= (csr & (1u << 27)) ? 0u : BT_RESET_BROWN_OUT;
    }
    return cause;
}

static const bt_xmem records = {.read = xmem_read, .write = xmem_write, .size = EEPROM_SIZE,
                                .page_size = EEPROM_PAGE};
static const bt_xmem settings = {.read = nvm_read, .write = nvm_write, .size = 1024u,
                                 .page_size = 128u};

static const bt_hal hal = {.rtc_get = rtc_get, .rtc_set = rtc_set, .millis = millis,
                           .delay_ms = delay_ms, .sleep_until = sleep_until,
                           .uart_read = uart_read, .uart_write = uart_write,
                           .spi_transfer = spi_transfer, .module_power = module_power,
                           .battery_mv = battery_mv, .board_temp_c100 = board_temp_c100,
                           .watchdog_kick = watchdog_kick, .reset_cause = reset_cause,
                           .records = &records, .settings = &settings};

static void uart_init(uint32_t base)
{
    USART_BRR(base) = 16000000u / 115200u;
    USART_CR1(base) = 1u << 5 | 1u << 3 | 1u << 2 | 1u; /* RXNEIE, TE, RE, UE */
}

const bt_hal *board_init(void);
const bt_hal *board_init(void)
{
    RCC_CR |= 1u; /* HSI16 on */
    (void)wait_set(&RCC_CR, 1u << 2);
    RCC_CFGR = (RCC_CFGR & ~3u) | 1u; /* system clock = HSI16 */
    RCC_IOPENR |= 3u;                 /* GPIOA, GPIOB */
    RCC_APB2ENR |= 1u << 14 | 1u << 12 | 1u << 9; /* USART1, SPI1, ADC */
    RCC_APB1ENR |= 1u << 17 | 1u << 21 | 1u << 28; /* USART2, I2C1, PWR */
    pin_mode(GPIOA_BASE, 9, 2, 4);
    pin_mode(GPIOA_BASE, 10, 2, 4);
    pin_mode(GPIOA_BASE, 2, 2, 4);
    pin_mode(GPIOA_BASE, 3, 2, 4);
    pin_mode(GPIOA_BASE, 5, 2, 0);
    pin_mode(GPIOA_BASE, 6, 2, 0);
    pin_mode(GPIOA_BASE, 7, 2, 0);
    pin_mode(GPIOA_BASE, 4, 1, 0);
    GPIO_BSRR(GPIOA_BASE) = 1u << 4;
    pin_mode(GPIOB_BASE, 8, 2, 4);
    pin_mode(GPIOB_BASE, 9, 2, 4);
    GPIO_OTYPER(GPIOB_BASE) |= 3u << 8; /* open drain for I2C */
    pin_mode(GPIOB_BASE, 0, 1, 0);
    pin_mode(GPIOA_BASE, 0, 3, 0); /* analog */
    uart_init(USART1_BASE);
    uart_init(USART2_BASE);
    SPI_CR1 = 1u << 9 | 1u << 8 | 1u << 6 | 2u << 3 | 1u << 2 | 1u; /* SSM SSI SPE /8 MSTR CPHA */
    I2C_TIMINGR = 0x00503D58u; /* 100 kHz at 16 MHz */
    I2C_CR1 = 1u;
    ADC_CFGR2 = 3u << 30; /* PCLK/1 */
    ADC_SMPR = 7u;
    ADC_CR |= 1u; /* ADEN */
    PWR_CR |= 1u << 8; /* DBP: RTC registers writable */
    RCC_CSR |= 1u << 8; /* LSE on */
    (void)wait_set(&RCC_CSR, 1u << 9);
    RCC_CSR |= 1u << 16 | 1u << 18; /* RTC clock = LSE, RTCEN */
    SYST_RVR = 16000u - 1u;
    SYST_CSR = 7u;
    NVIC_ISER = 1u << IRQ_USART1 | 1u << IRQ_USART2;
    IWDG_KR = 0xCCCCu; /* start the watchdog */
    IWDG_KR = 0x5555u;
    IWDG_PR = 4u;      /* /64: 37 kHz LSI -> ~1.7 ms per count */
    IWDG_RLR = 0xFFFu; /* ~7 s */
    return &hal;
}
