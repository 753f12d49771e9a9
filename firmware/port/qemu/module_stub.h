/* A stub measurement module inside the port (the microbit has one UART, which carries
 * the PC link): it answers MODULE_MEASURE (payload [1, seq, 0x41, averaging u16]) after
 * the averaging time with the same 44-byte reply as the host board's stub, while its
 * power is on. The core talks to it through uart_write/uart_read(BT_UART_MODULE). */
#ifndef BT_MODULE_STUB_H
#define BT_MODULE_STUB_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define STUB_RX_MAX 32u  /* a request is 9 wire bytes; anything longer is not for us */
#define STUB_TX_MAX 64u  /* a 44-byte reply is 48 wire bytes */

typedef struct {
    bool powered;
    uint8_t rx[STUB_RX_MAX];
    size_t rx_len;
    bool rx_overflow;
    bool pending;           /* a MEASURE is being averaged */
    uint32_t reply_at_ms;
    uint8_t seq;
    uint16_t averaging_s;
    uint8_t tx[STUB_TX_MAX]; /* reply wire bytes not yet read by the controller */
    size_t tx_len, tx_pos;
} module_stub;

/* Switching the power off makes the module forget its request and unread reply. */
void stub_power(module_stub *m, bool on);

/* Bytes from the controller; a complete MEASURE request starts the averaging. */
void stub_receive(module_stub *m, const uint8_t *buf, size_t len, uint32_t now_ms);

/* Reply bytes for the controller (0 if none); `t` is the RTC time for the reply. */
size_t stub_transmit(module_stub *m, uint8_t *buf, size_t cap, uint32_t now_ms, uint32_t t);

/* True when the controller has something to read now (or will at the next transmit). */
bool stub_has_output(const module_stub *m, uint32_t now_ms);

#endif
