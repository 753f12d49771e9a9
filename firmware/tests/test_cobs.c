/* COBS against the shared vectors, plus round trips and malformed input. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bt/cobs.h"
#include "vectors.h"

static void encodes_and_decodes_vectors(void **state)
{
    (void)state;
    uint8_t out[600];
    for (size_t k = 0; k < COBS_VECTORS_COUNT; k++) {
        const bt_vector *v = &cobs_vectors[k];
        size_t n = bt_cobs_encode(v->a, v->a_len, out, sizeof out);
        assert_int_equal(n, v->b_len);
        assert_memory_equal(out, v->b, n);
        assert_null(memchr(out, 0, n));
        size_t m = 0;
        assert_int_equal(bt_cobs_decode(v->b, v->b_len, out, sizeof out, &m), 0);
        assert_int_equal(m, v->a_len);
        if (m) {
            assert_memory_equal(out, v->a, m);
        }
    }
}

static void round_trips_every_length_and_zero_pattern(void **state)
{
    (void)state;
    uint8_t in[600], enc[700], dec[600];
    uint32_t x = 12345u;
    for (size_t len = 0; len <= 520; len++) {
        for (size_t i = 0; i < len; i++) {
            x = x * 1103515245u + 12345u;
            in[i] = (uint8_t)((x >> 16) % 7u == 0 ? 0 : (x >> 8));
        }
        size_t n = bt_cobs_encode(in, len, enc, sizeof enc);
        assert_true(n > 0 && n <= BT_COBS_MAX_ENCODED(len));
        size_t m = 0;
        assert_int_equal(bt_cobs_decode(enc, n, dec, sizeof dec, &m), 0);
        assert_int_equal(m, len);
        if (len) {
            assert_memory_equal(dec, in, len);
        }
    }
}

static void refuses_small_buffers_and_bad_blocks(void **state)
{
    (void)state;
    uint8_t in[10] = {1, 2, 3, 0, 5, 6, 7, 8, 9, 10};
    uint8_t out[16];
    size_t m = 0;
    assert_int_equal(bt_cobs_encode(in, sizeof in, out, 5), 0);
    const uint8_t zero_inside[] = {0x03, 0x41, 0x00, 0x01};
    assert_int_equal(bt_cobs_decode(zero_inside, sizeof zero_inside, out, sizeof out, &m), -1);
    const uint8_t overrun[] = {0x05, 0x41, 0x42};
    assert_int_equal(bt_cobs_decode(overrun, sizeof overrun, out, sizeof out, &m), -1);
    const uint8_t fine[] = {0x04, 0x41, 0x42, 0x43, 0x02, 0x44};
    assert_int_equal(bt_cobs_decode(fine, sizeof fine, out, 3, &m), -1);
    assert_int_equal(bt_cobs_decode(fine, sizeof fine, out, sizeof out, &m), 0);
    assert_int_equal(m, 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(encodes_and_decodes_vectors),
        cmocka_unit_test(round_trips_every_length_and_zero_pattern),
        cmocka_unit_test(refuses_small_buffers_and_bad_blocks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
