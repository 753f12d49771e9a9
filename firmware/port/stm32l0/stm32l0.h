/* The STM32L0x3 registers and bits this port uses, as plain volatile addresses.
 *
 * Addresses and bit positions are from RM0367 (STM32L0x3 reference manual) and agree with
 * ST's CMSIS device header for the STM32L073; the factory calibration addresses are from
 * the STM32L073 datasheet ("Embedded internal reference voltage", "Temperature sensor").
 * Only what the port touches is listed; every other bit is left at its reset value. */
#ifndef BT_STM32L0_H
#define BT_STM32L0_H

#include <stdint.h>

/* Register and memory access, and the few CPU instructions the port needs. A host test
 * (tests/test_board.c) defines these first to run board.c against simulated peripherals. */
#ifndef REG
#define REG(addr) (*(volatile uint32_t *)(addr))
#define MEM8(addr) (*(volatile uint8_t *)(addr))
#define MEM16(addr) (*(volatile const uint16_t *)(addr))
#define MEM32(addr) (*(volatile uint32_t *)(addr))
#define CPU_WFI() __asm volatile("wfi" ::: "memory")
#define CPU_IRQ_OFF() __asm volatile("cpsid i" ::: "memory")
#define CPU_IRQ_ON() __asm volatile("cpsie i" ::: "memory")
#define CPU_DEEP_WFI() __asm volatile("dsb\n wfi\n isb" ::: "memory")
#endif
#define BIT(n) (1u << (n))

/* ---- memories ---- */
#define SRAM_BASE 0x20000000u
#define SRAM_SIZE (20u * 1024u)
#define DATA_EEPROM_BASE 0x08080000u
#define DATA_EEPROM_SIZE 6144u

/* factory calibration (system memory), measured with VDDA = 3.0 V */
#define VREFINT_CAL MEM16(0x1FF80078u) /* VREFINT raw, 12 bit */
#define TS_CAL1 MEM16(0x1FF8007Au)     /* sensor raw at 30 degC */
#define TS_CAL2 MEM16(0x1FF8007Eu)     /* sensor raw at 130 degC */
#define CAL_VDDA_MV 3000u
#define TS_CAL1_C 30
#define TS_CAL2_C 130

/* ---- RCC ---- */
#define RCC_BASE 0x40021000u
#define RCC_CR REG(RCC_BASE + 0x00u)
#define RCC_CFGR REG(RCC_BASE + 0x0Cu)
#define RCC_IOPENR REG(RCC_BASE + 0x2Cu)
#define RCC_APB2ENR REG(RCC_BASE + 0x34u)
#define RCC_APB1ENR REG(RCC_BASE + 0x38u)
#define RCC_CCIPR REG(RCC_BASE + 0x4Cu)
#define RCC_CSR REG(RCC_BASE + 0x50u)

#define RCC_CR_HSI16ON BIT(0)
#define RCC_CR_HSI16RDYF BIT(2)

#define RCC_CFGR_SW_MASK 3u
#define RCC_CFGR_SW_HSI16 1u
#define RCC_CFGR_SWS_MASK (3u << 2)
#define RCC_CFGR_SWS_HSI16 (1u << 2)
#define RCC_CFGR_STOPWUCK BIT(15) /* wake from Stop on HSI16 (not MSI) */

#define RCC_IOPENR_GPIOA BIT(0)
#define RCC_IOPENR_GPIOB BIT(1)

#define RCC_APB2ENR_SYSCFG BIT(0)
#define RCC_APB2ENR_ADC BIT(9)
#define RCC_APB2ENR_SPI1 BIT(12)
#define RCC_APB2ENR_USART1 BIT(14)
#define RCC_APB2ENR_DBG BIT(22)

#define RCC_APB1ENR_USART2 BIT(17)
#define RCC_APB1ENR_I2C1 BIT(21)
#define RCC_APB1ENR_PWR BIT(28)

#define RCC_CCIPR_USART1SEL_MASK 3u
#define RCC_CCIPR_USART1SEL_HSI16 2u /* kernel clock that can run in Stop mode */

/* RCC_CSR: oscillators of the RTC domain (write-protected by PWR_CR.DBP) and reset flags */
#define RCC_CSR_LSION BIT(0)
#define RCC_CSR_LSIRDY BIT(1)
#define RCC_CSR_LSEON BIT(8)
#define RCC_CSR_LSERDY BIT(9)
#define RCC_CSR_LSEDRV_MASK (3u << 11)
#define RCC_CSR_LSEDRV_MEDLOW (1u << 11)
#define RCC_CSR_RTCSEL_MASK (3u << 16)
#define RCC_CSR_RTCSEL_LSE (1u << 16)
#define RCC_CSR_RTCSEL_LSI (2u << 16)
#define RCC_CSR_RTCEN BIT(18)
#define RCC_CSR_RTCRST BIT(19)
#define RCC_CSR_RMVF BIT(23)
#define RCC_CSR_FWRSTF BIT(24)   /* firewall */
#define RCC_CSR_OBLRSTF BIT(25)  /* option byte loader */
#define RCC_CSR_PINRSTF BIT(26)  /* NRST low: also set by every internal reset (RM0367 6.1.2) */
#define RCC_CSR_PORRSTF BIT(27)  /* POR/PDR and BOR: one flag for all power resets */
#define RCC_CSR_SFTRSTF BIT(28)  /* SYSRESETREQ */
#define RCC_CSR_IWDGRSTF BIT(29)
#define RCC_CSR_WWDGRSTF BIT(30)
#define RCC_CSR_LPWRRSTF BIT(31) /* Stop/Standby entry with nRST_STOP/nRST_STDBY = 0 */

/* ---- PWR ---- */
#define PWR_BASE 0x40007000u
#define PWR_CR REG(PWR_BASE + 0x00u)
#define PWR_CSR REG(PWR_BASE + 0x04u)

#define PWR_CR_LPSDSR BIT(0) /* low-power regulator in deep sleep */
#define PWR_CR_PDDS BIT(1)   /* 0: Stop, 1: Standby */
#define PWR_CR_CWUF BIT(2)
#define PWR_CR_DBP BIT(8)    /* RTC domain writable */
#define PWR_CR_ULP BIT(9)    /* VREFINT off in low-power modes */
#define PWR_CR_FWU BIT(10)   /* do not wait for VREFINT on wake-up */
#define PWR_CR_VOS_MASK (3u << 11)
#define PWR_CR_VOS_RANGE2 (2u << 11) /* 1.5 V core: up to 16 MHz with 1 wait state */

#define PWR_CSR_VOSF BIT(4)

/* ---- FLASH / option bytes ---- */
#define FLASH_R_BASE 0x40022000u
#define FLASH_ACR REG(FLASH_R_BASE + 0x00u)
#define FLASH_PECR REG(FLASH_R_BASE + 0x04u)
#define FLASH_PEKEYR REG(FLASH_R_BASE + 0x0Cu)
#define FLASH_SR REG(FLASH_R_BASE + 0x18u)
#define FLASH_OPTR REG(FLASH_R_BASE + 0x1Cu)

#define FLASH_ACR_LATENCY BIT(0) /* 1 wait state */
#define FLASH_PECR_PELOCK BIT(0) /* set: PECR and the data EEPROM locked (the reset state) */
#define FLASH_PEKEY1 0x89ABCDEFu
#define FLASH_PEKEY2 0x02030405u
#define FLASH_SR_BSY BIT(0)
#define FLASH_SR_WRITE_ERRORS 0x32700u /* WRPERR PGAERR SIZERR RDERR NOTZEROERR FWWERR */
#define FLASH_OPTR_BOR_LEV_SHIFT 16u
#define FLASH_OPTR_BOR_LEV_MASK (0xFu << 16)
#define FLASH_OPTR_IWDG_SW BIT(20)   /* 1: watchdog started by software */
#define FLASH_OPTR_nRST_STOP BIT(21) /* 1: entering Stop does not reset */
/* BOR_LEV codes: 0x0-0x7 off (PDR ~1.5 V), 0x8 1.7-1.8 V, 0x9 1.9-2.0 V, 0xA 2.3-2.4 V,
 * 0xB 2.55-2.65 V, 0xC 2.8-2.9 V (falling-edge thresholds, datasheet for the limits) */

/* ---- GPIO ---- */
#define GPIOA_BASE 0x50000000u
#define GPIOB_BASE 0x50000400u
#define GPIO_MODER(b) REG((b) + 0x00u)
#define GPIO_OTYPER(b) REG((b) + 0x04u)
#define GPIO_OSPEEDR(b) REG((b) + 0x08u)
#define GPIO_PUPDR(b) REG((b) + 0x0Cu)
#define GPIO_IDR(b) REG((b) + 0x10u)
#define GPIO_BSRR(b) REG((b) + 0x18u)
#define GPIO_AFRL(b) REG((b) + 0x20u)
#define GPIO_AFRH(b) REG((b) + 0x24u)

#define GPIO_MODE_INPUT 0u
#define GPIO_MODE_OUTPUT 1u
#define GPIO_MODE_AF 2u
#define GPIO_MODE_ANALOG 3u

/* ---- USART ---- */
#define USART1_BASE 0x40013800u
#define USART2_BASE 0x40004400u
#define USART_CR1(b) REG((b) + 0x00u)
#define USART_CR3(b) REG((b) + 0x08u)
#define USART_BRR(b) REG((b) + 0x0Cu)
#define USART_ISR(b) REG((b) + 0x1Cu)
#define USART_ICR(b) REG((b) + 0x20u)
#define USART_RDR(b) REG((b) + 0x24u)
#define USART_TDR(b) REG((b) + 0x28u)

#define USART_CR1_UE BIT(0)
#define USART_CR1_UESM BIT(1) /* may wake the MCU from Stop (kernel clock HSI16 or LSE) */
#define USART_CR1_RE BIT(2)
#define USART_CR1_TE BIT(3)
#define USART_CR1_RXNEIE BIT(5)
#define USART_CR3_WUS_START (2u << 20) /* wake-up on start-bit detection */
#define USART_CR3_WUFIE BIT(22)
#define USART_CR3_UCESM BIT(23) /* kernel clock kept in Stop: needed to receive the waking byte */
#define USART_ISR_PE BIT(0)
#define USART_ISR_FE BIT(1)
#define USART_ISR_NF BIT(2)
#define USART_ISR_ORE BIT(3)
#define USART_ISR_RXNE BIT(5)
#define USART_ISR_TC BIT(6)
#define USART_ISR_TXE BIT(7)
#define USART_ISR_BUSY BIT(16)
#define USART_ISR_WUF BIT(20)
#define USART_ISR_REACK BIT(22)
#define USART_ICR_ERRORS 0x0Fu /* PECF FECF NCF ORECF */
#define USART_ICR_WUCF BIT(20)

/* ---- SPI1 ---- */
#define SPI1_BASE 0x40013000u
#define SPI_CR1 REG(SPI1_BASE + 0x00u)
#define SPI_SR REG(SPI1_BASE + 0x08u)
#define SPI_DR MEM8(SPI1_BASE + 0x0Cu)
#define SPI_CR1_CPHA BIT(0)
#define SPI_CR1_MSTR BIT(2)
#define SPI_CR1_BR_DIV8 (2u << 3)
#define SPI_CR1_SPE BIT(6)
#define SPI_CR1_SSI BIT(8)
#define SPI_CR1_SSM BIT(9)
#define SPI_SR_RXNE BIT(0)
#define SPI_SR_TXE BIT(1)
#define SPI_SR_BSY BIT(7)

/* ---- I2C1 ---- */
#define I2C1_BASE 0x40005400u
#define I2C_CR1 REG(I2C1_BASE + 0x00u)
#define I2C_CR2 REG(I2C1_BASE + 0x04u)
#define I2C_TIMINGR REG(I2C1_BASE + 0x10u)
#define I2C_ISR REG(I2C1_BASE + 0x18u)
#define I2C_ICR REG(I2C1_BASE + 0x1Cu)
#define I2C_RXDR REG(I2C1_BASE + 0x24u)
#define I2C_TXDR REG(I2C1_BASE + 0x28u)

#define I2C_CR1_PE BIT(0)
#define I2C_CR2_RD_WRN BIT(10)
#define I2C_CR2_START BIT(13)
#define I2C_CR2_STOP BIT(14)
#define I2C_CR2_NBYTES_SHIFT 16u
#define I2C_CR2_AUTOEND BIT(25)
#define I2C_ISR_TXE BIT(0)
#define I2C_ISR_TXIS BIT(1)
#define I2C_ISR_RXNE BIT(2)
#define I2C_ISR_NACKF BIT(4)
#define I2C_ISR_STOPF BIT(5)
#define I2C_ISR_TC BIT(6)
#define I2C_ISR_BERR BIT(8)
#define I2C_ISR_ARLO BIT(9)
#define I2C_ISR_BUSY BIT(15)
#define I2C_ICR_ALL 0x3F38u /* ADDRCF NACKCF STOPCF BERRCF ARLOCF OVRCF PECCF TIMOUTCF ALERTCF */
/* RM0367 "Examples of timing settings for fI2CCLK = 16 MHz", Fast-mode 400 kHz:
 * PRESC 1 (tPRESC 125 ns), SCLL 0x9 (1.25 us), SCLH 0x3 (0.5 us), SDADEL 0x2 (250 ns),
 * SCLDEL 0x3 (500 ns). With the synchronisation and analog-filter delays added by the
 * peripheral, tLOW >= 1.3 us and tHIGH >= 0.6 us (I2C Fast-mode and the 24LC512's limits). */
#define I2C_TIMINGR_400K_16MHZ 0x10320309u

/* ---- RTC ---- */
#define RTC_BASE 0x40002800u
#define RTC_TR REG(RTC_BASE + 0x00u)
#define RTC_DR REG(RTC_BASE + 0x04u)
#define RTC_CR REG(RTC_BASE + 0x08u)
#define RTC_ISR REG(RTC_BASE + 0x0Cu)
#define RTC_PRER REG(RTC_BASE + 0x10u)
#define RTC_WUTR REG(RTC_BASE + 0x14u)
#define RTC_WPR REG(RTC_BASE + 0x24u)
#define RTC_SSR REG(RTC_BASE + 0x28u)

#define RTC_CR_WUCKSEL_DIV16 0u /* wake-up timer clock RTCCLK/16 */
#define RTC_CR_WUCKSEL_MASK 7u
#define RTC_CR_WUTE BIT(10)
#define RTC_CR_WUTIE BIT(14)
#define RTC_ISR_WUTWF BIT(2)
#define RTC_ISR_INITS BIT(4) /* calendar year != 0: set since the RTC domain reset */
#define RTC_ISR_RSF BIT(5)
#define RTC_ISR_INITF BIT(6)
#define RTC_ISR_INIT BIT(7)
#define RTC_ISR_WUTF BIT(10)

/* ---- EXTI ---- */
#define EXTI_BASE 0x40010400u
#define EXTI_IMR REG(EXTI_BASE + 0x00u)
#define EXTI_RTSR REG(EXTI_BASE + 0x08u)
#define EXTI_PR REG(EXTI_BASE + 0x14u)
#define EXTI_LINE_RTC_WAKEUP 20u /* configurable line: needs a rising edge */
#define EXTI_LINE_USART1 25u     /* direct line */

/* ---- SYSCFG ---- */
#define SYSCFG_BASE 0x40010000u
#define SYSCFG_CFGR3 REG(SYSCFG_BASE + 0x20u)
#define SYSCFG_CFGR3_EN_VREFINT BIT(0)
#define SYSCFG_CFGR3_ENBUF_VREFINT_ADC BIT(8)
#define SYSCFG_CFGR3_ENBUF_SENSOR_ADC BIT(9)
#define SYSCFG_CFGR3_VREFINT_RDYF BIT(30)

/* ---- IWDG ---- */
#define IWDG_BASE 0x40003000u
#define IWDG_KR REG(IWDG_BASE + 0x00u)
#define IWDG_PR REG(IWDG_BASE + 0x04u)
#define IWDG_RLR REG(IWDG_BASE + 0x08u)
#define IWDG_SR REG(IWDG_BASE + 0x0Cu)
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_ACCESS 0x5555u
#define IWDG_KEY_START 0xCCCCu

/* ---- ADC ---- */
#define ADC_BASE 0x40012400u
#define ADC_ISR REG(ADC_BASE + 0x00u)
#define ADC_CR REG(ADC_BASE + 0x08u)
#define ADC_CFGR1 REG(ADC_BASE + 0x0Cu)
#define ADC_CFGR2 REG(ADC_BASE + 0x10u)
#define ADC_SMPR REG(ADC_BASE + 0x14u)
#define ADC_CHSELR REG(ADC_BASE + 0x28u)
#define ADC_DR REG(ADC_BASE + 0x40u)
#define ADC_CCR REG(ADC_BASE + 0x308u)

#define ADC_ISR_ADRDY BIT(0)
#define ADC_ISR_EOC BIT(2)
#define ADC_ISR_EOS BIT(3)
#define ADC_ISR_OVR BIT(4)
#define ADC_ISR_EOCAL BIT(11)
#define ADC_CR_ADEN BIT(0)
#define ADC_CR_ADDIS BIT(1)
#define ADC_CR_ADSTART BIT(2)
#define ADC_CR_ADSTP BIT(4)
#define ADC_CR_ADVREGEN BIT(28)
#define ADC_CR_ADCAL BIT(31)
#define ADC_CFGR2_CKMODE_PCLK_DIV2 (1u << 30)
#define ADC_SMPR_160_5 7u /* 160.5 ADC clocks: 20 us at 8 MHz (VREFINT/sensor need >= 10 us) */
#define ADC_CCR_VREFEN BIT(22)
#define ADC_CCR_TSEN BIT(23)
#define ADC_CH_BATTERY 0u
#define ADC_CH_VREFINT 17u
#define ADC_CH_TEMP 18u

/* ---- DBGMCU (bench builds only) ---- */
#define DBGMCU_CR REG(0x40015804u)
#define DBGMCU_APB1_FZ REG(0x40015808u)
#define DBGMCU_CR_DBG_STOP BIT(1)
#define DBGMCU_APB1_FZ_IWDG BIT(12)

/* ---- Cortex-M0+ ---- */
#define SYST_CSR REG(0xE000E010u)
#define SYST_RVR REG(0xE000E014u)
#define SYST_CVR REG(0xE000E018u)
#define SYST_CSR_ENABLE BIT(0)
#define SYST_CSR_TICKINT BIT(1)
#define SYST_CSR_CLKSOURCE BIT(2)
#define NVIC_ISER REG(0xE000E100u)
#define SCB_ICSR REG(0xE000ED04u)
#define SCB_ICSR_PENDSTCLR BIT(25)
#define SCB_AIRCR REG(0xE000ED0Cu)
#define SCB_AIRCR_SYSRESETREQ 0x05FA0004u
#define SCB_SCR REG(0xE000ED10u)
#define SCB_SCR_SLEEPDEEP BIT(2)

#define IRQ_RTC 2u
#define IRQ_USART1 27u
#define IRQ_USART2 28u

#endif
