/* CRC-16/CCITT-FALSE (frames) and CRC-32/ISO-HDLC (records, whole-log check). */
#ifndef BT_CRC_H
#define BT_CRC_H

#include <stddef.h>
#include <stdint.h>

#define BT_CRC16_INIT 0xFFFFu
#define BT_CRC32_INIT 0u

/* CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor.
 * Check value over "123456789": 0x29B1. Pass the previous result to continue. */
uint16_t bt_crc16(uint16_t crc, const uint8_t *data, size_t len);

/* CRC-32 (ISO-HDLC, as zlib): poly 0x04C11DB7 reflected, init and xorout 0xFFFFFFFF.
 * Check value over "123456789": 0xCBF43926. Start with BT_CRC32_INIT; chainable. */
uint32_t bt_crc32(uint32_t crc, const uint8_t *data, size_t len);

#endif
