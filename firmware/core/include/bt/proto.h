/* The PC protocol server: frames in on the PC UART, requests decoded and answered
 * through the controller's operations (device.h), replies framed out. It owns its
 * buffers and the reply cache; it never touches the controller's state directly. */
#ifndef BT_PROTO_H
#define BT_PROTO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bt/frame.h"
#include "bt/hal.h"

struct bt_device;

typedef struct {
    const bt_hal *hal;
    bt_frame_rx rx;
    /* the reply cache: the last executed request's key and its reply */
    uint8_t reply[BT_FRAME_MAX_PAYLOAD];
    size_t reply_len;
    bool cache_valid;
    uint8_t cache_seq, cache_cmd;
    uint16_t cache_key; /* CRC-16 of the whole cached request */
} bt_proto;

void bt_proto_init(bt_proto *p, const bt_hal *hal);

/* Serve what has arrived on the PC link (bounded work per call). */
void bt_proto_poll(bt_proto *p, struct bt_device *dev);

/* Answer one request payload; returns the reply payload (in p->reply) length. */
size_t bt_proto_handle(bt_proto *p, struct bt_device *dev, const uint8_t *req, size_t len);

#endif
