/* Frames against the shared vectors, corrupted frames, and the byte receiver. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bt/frame.h"
#include "vectors.h"

static void encodes_and_decodes_vectors(void **state)
{
    (void)state;
    uint8_t wire[BT_FRAME_MAX_WIRE], payload[BT_FRAME_MAX_PAYLOAD];
    for (size_t k = 0; k < FRAME_VECTORS_COUNT; k++) {
        const bt_vector *v = &frame_vectors[k];
        size_t n = bt_frame_encode(v->a, v->a_len, wire, sizeof wire);
        assert_int_equal(n, v->b_len);
        assert_memory_equal(wire, v->b, n);
        size_t m = 0;
        assert_int_equal(bt_frame_decode(v->b, v->b_len - 1, payload, sizeof payload, &m),
                         BT_FRAME_OK);
        assert_int_equal(m, v->a_len);
        if (m) {
            assert_memory_equal(payload, v->a, m);
        }
    }
}

static bt_frame_status expected(const char *tag)
{
    if (strcmp(tag, "crc") == 0) {
        return BT_FRAME_ERR_CRC;
    }
    if (strcmp(tag, "short") == 0) {
        return BT_FRAME_ERR_SHORT;
    }
    if (strcmp(tag, "cobs") == 0) {
        return BT_FRAME_ERR_COBS;
    }
    return BT_FRAME_ERR_LONG;
}

static void rejects_bad_frames(void **state)
{
    (void)state;
    uint8_t payload[BT_FRAME_MAX_PAYLOAD];
    for (size_t k = 0; k < BAD_FRAME_VECTORS_COUNT; k++) {
        const bt_vector *v = &bad_frame_vectors[k];
        size_t m = 0;
        assert_int_equal(bt_frame_decode(v->a, v->a_len, payload, sizeof payload, &m),
                         expected(v->tag));
    }
}

static void refuses_oversized_payload(void **state)
{
    (void)state;
    uint8_t big[BT_FRAME_MAX_PAYLOAD + 1] = {0};
    uint8_t wire[BT_FRAME_MAX_WIRE + 8];
    assert_int_equal(bt_frame_encode(big, sizeof big, wire, sizeof wire), 0);
    assert_true(bt_frame_encode(big, BT_FRAME_MAX_PAYLOAD, wire, sizeof wire) > 0);
    assert_int_equal(bt_frame_encode(big, 10, wire, 5), 0);
}

static void receiver_splits_stream_and_drops_overflow(void **state)
{
    (void)state;
    bt_frame_rx rx;
    bt_frame_rx_init(&rx);
    const bt_vector *v = &frame_vectors[1];
    int frames = 0;
    /* delimiter noise, a good frame, an overlong run, then the good frame again */
    assert_false(bt_frame_rx_push(&rx, 0));
    for (int rep = 0; rep < 2; rep++) {
        for (size_t i = 0; i < v->b_len; i++) {
            if (bt_frame_rx_push(&rx, v->b[i])) {
                frames++;
                assert_false(rx.overflow);
                assert_int_equal(rx.len, v->b_len - 1);
                assert_memory_equal(rx.buf, v->b, rx.len);
            }
        }
        if (rep == 0) {
            for (size_t i = 0; i < BT_FRAME_MAX_WIRE + 10; i++) {
                assert_false(bt_frame_rx_push(&rx, 0x55));
            }
            assert_true(bt_frame_rx_push(&rx, 0));
            assert_true(rx.overflow);
        }
    }
    assert_int_equal(frames, 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(encodes_and_decodes_vectors),
        cmocka_unit_test(rejects_bad_frames),
        cmocka_unit_test(refuses_oversized_payload),
        cmocka_unit_test(receiver_splits_stream_and_drops_overflow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
