/* The few STM32L0x3 registers this port uses (RM0367), as plain volatile addresses. */
#ifndef BT_STM32L0_H
#define BT_STM32L0_H

#include <stdint.h>

#define REG(addr) (*(volatile uint32_t *)(addr))

#define RCC_BASE 0x40021000u
#define RCC_CR REG(RCC_BASE + 0x00u)
#define RCC_CFGR REG(RCC_BASE + 0x0Cu)
#define RCC_IOPENR REG(RCC_BASE + 0x2Cu)
#define RCC_APB2ENR REG(RCC_BASE + 0x34u)
#define RCC_APB1ENR REG(RCC_BASE + 0x38u)
#define RCC_CCIPR REG(RCC_BASE + 0x4Cu)
#define RCC_CSR REG(RCC_BASE + 0x50u)

#define GPIOA_BASE 0x50000000u
#define GPIOB_BASE 0x50000400u
#define GPIO_MODER(b) REG((b) + 0x00u)
#define GPIO_OTYPER(b) REG((b) + 0x04u)
#define GPIO_OSPEEDR(b) REG((b) + 0x08u)
#define GPIO_PUPDR(b) REG((b) + 0x0Cu)
#define GPIO_BSRR(b) REG((b) + 0x18u)
#define GPIO_AFRL(b) REG((b) + 0x20u)
#define GPIO_AFRH(b) REG((b) + 0x24u)

#define USART1_BASE 0x40013800u
#define USART2_BASE 0x40004400u
#define USART_CR1(b) REG((b) + 0x00u)
#define USART_BRR(b) REG((b) + 0x0Cu)
#define USART_ISR(b) REG((b) + 0x1Cu)
#define USART_ICR(b) REG((b) + 0x20u)
#define USART_RDR(b) REG((b) + 0x24u)
#define USART_TDR(b) REG((b) + 0x28u)

#define SPI1_BASE 0x40013000u
#define SPI_CR1 REG(SPI1_BASE + 0x00u)
#define SPI_SR REG(SPI1_BASE + 0x08u)
#define SPI_DR (*(volatile uint8_t *)(SPI1_BASE + 0x0Cu))

#define I2C1_BASE 0x40005400u
#define I2C_CR1 REG(I2C1_BASE + 0x00u)
#define I2C_CR2 REG(I2C1_BASE + 0x04u)
#define I2C_TIMINGR REG(I2C1_BASE + 0x10u)
#define I2C_ISR REG(I2C1_BASE + 0x18u)
#define I2C_ICR REG(I2C1_BASE + 0x1Cu)
#define I2C_RXDR REG(I2C1_BASE + 0x24u)
#define I2C_TXDR REG(I2C1_BASE + 0x28u)

#define RTC_BASE 0x40002800u
#define RTC_TR REG(RTC_BASE + 0x00u)
#define RTC_DR REG(RTC_BASE + 0x04u)
#define RTC_ISR REG(RTC_BASE + 0x0Cu)
#define RTC_PRER REG(RTC_BASE + 0x10u)
#define RTC_WPR REG(RTC_BASE + 0x24u)

#define PWR_BASE 0x40007000u
#define PWR_CR REG(PWR_BASE + 0x00u)
#define PWR_CSR REG(PWR_BASE + 0x04u)

#define FLASH_BASE_R 0x40022000u
#define FLASH_PECR REG(FLASH_BASE_R + 0x04u)
#define FLASH_PEKEYR REG(FLASH_BASE_R + 0x0Cu)
#define FLASH_SR REG(FLASH_BASE_R + 0x18u)
#define DATA_EEPROM_BASE 0x08080000u
#define DATA_EEPROM_SIZE 6144u

#define IWDG_KR REG(0x40003000u)
#define IWDG_PR REG(0x40003004u)
#define IWDG_RLR REG(0x40003008u)

#define ADC_BASE 0x40012400u
#define ADC_ISR REG(ADC_BASE + 0x00u)
#define ADC_CR REG(ADC_BASE + 0x08u)
#define ADC_CFGR2 REG(ADC_BASE + 0x10u)
#define ADC_SMPR REG(ADC_BASE + 0x14u)
#define ADC_CHSELR REG(ADC_BASE + 0x28u)
#define ADC_DR REG(ADC_BASE + 0x40u)

#define SYST_CSR REG(0xE000E010u)
#define SYST_RVR REG(0xE000E014u)
#define NVIC_ISER REG(0xE000E100u)
#define SCB_AIRCR REG(0xE000ED0Cu)

#define IRQ_USART1 27u
#define IRQ_USART2 28u

#endif
