/* CRCs against the shared protocol vectors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "bt/crc.h"
#include "vectors.h"

static void crc16_matches_vectors(void **state)
{
    (void)state;
    for (size_t k = 0; k < CRC16_VECTORS_COUNT; k++) {
        const bt_vector *v = &crc16_vectors[k];
        assert_int_equal(bt_crc16(BT_CRC16_INIT, v->a, v->a_len), v->value);
    }
}

static void crc16_check_value_and_chaining(void **state)
{
    (void)state;
    const uint8_t check[] = "123456789";
    assert_int_equal(bt_crc16(BT_CRC16_INIT, check, 9), 0x29B1);
    uint16_t part = bt_crc16(BT_CRC16_INIT, check, 4);
    assert_int_equal(bt_crc16(part, check + 4, 5), 0x29B1);
}

static void crc32_matches_vectors(void **state)
{
    (void)state;
    for (size_t k = 0; k < CRC32_VECTORS_COUNT; k++) {
        const bt_vector *v = &crc32_vectors[k];
        assert_int_equal(bt_crc32(BT_CRC32_INIT, v->a, v->a_len), v->value);
    }
    const uint8_t check[] = "123456789";
    uint32_t part = bt_crc32(BT_CRC32_INIT, check, 3);
    assert_int_equal(bt_crc32(part, check + 3, 6), 0xCBF43926u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crc16_matches_vectors),
        cmocka_unit_test(crc16_check_value_and_chaining),
        cmocka_unit_test(crc32_matches_vectors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
