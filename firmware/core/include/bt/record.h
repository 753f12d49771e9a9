/* One measurement record: what the controller stores per measurement (64 bytes). */
#ifndef BT_RECORD_H
#define BT_RECORD_H

#include <stdint.h>

#define BT_RECORD_SIZE 64u

/* status bits */
#define BT_REC_OK_ANGLES 0x0001u    /* the module returned angles */
#define BT_REC_OK_RAW 0x0002u       /* the module returned raw sensor means */
#define BT_REC_OK_BOREHOLE 0x0004u  /* the PT100 reading is valid */
#define BT_REC_CLOCK_SET 0x0008u    /* the time comes from a set clock */
#define BT_REC_SURFACE 0x0010u      /* a MEASURE NOW surface check, not scheduled */
#define BT_REC_RETRIED 0x0020u      /* the module needed more than one request */
#define BT_REC_DAMAGED 0x0040u      /* the log lost this record (both copies bad): no data */
#define BT_REC_MISSED 0x0080u       /* stations passed while the tool could not measure:
                                       time = due time of the last one, attempts = how many */

typedef struct {
    uint32_t epoch;           /* log generation; an erase starts a new one */
    uint32_t seq;             /* index of the record within its epoch, from 0 */
    uint32_t time;            /* seconds since 1970-01-01 UTC */
    int32_t inc_e4;           /* inclination, 1e-4 degree */
    int32_t azi_e4;           /* azimuth, 1e-4 degree, 0..3 600 000 */
    int32_t tf_e4;            /* toolface, 1e-4 degree */
    int16_t module_temp_c100; /* module temperature, 0.01 degC */
    int16_t borehole_temp_c100; /* PT100 temperature, 0.01 degC */
    float raw[6];             /* mean outputs g1 g2 g3 a1 a2 a3, pulses/s */
    uint16_t status;          /* BT_REC_* */
    uint16_t faults;          /* BT_FAULT_* seen during this measurement */
    uint16_t duration_s;      /* averaging time */
    uint16_t attempts;        /* module requests made */
} bt_record;

/* Serialise little-endian with a CRC-32 over bytes 0..59 in bytes 60..63. */
void bt_record_encode(const bt_record *rec, uint8_t out[BT_RECORD_SIZE]);

/* Parse; returns 0 if the CRC matches, -1 otherwise (rec is then unspecified). */
int bt_record_decode(const uint8_t in[BT_RECORD_SIZE], bt_record *rec);

/* Little-endian helpers shared by the storage and protocol code. */
void bt_put_u16(uint8_t *p, uint16_t v);
void bt_put_u32(uint8_t *p, uint32_t v);
uint16_t bt_get_u16(const uint8_t *p);
uint32_t bt_get_u32(const uint8_t *p);

#endif
