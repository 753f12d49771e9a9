/* Configuration rules, schedule times, and the two-copy settings store under power cuts. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bt/config.h"
#include "bt/settings.h"
#include "xmem_sim.h"

#define NOW 1800000000u

static bt_config continuous(void)
{
    bt_config c;
    bt_config_default(&c);
    c.mode = BT_MODE_CONTINUOUS;
    c.first_time = NOW + 600u;
    c.interval_s = 300u;
    c.count = 10u;
    c.latitude_e6 = 34123456;
    c.longitude_e6 = 103123456;
    return c;
}

static bt_config timed(uint8_t n, const uint16_t *times)
{
    bt_config c;
    bt_config_default(&c);
    c.mode = BT_MODE_TIMED;
    c.n_times = n;
    memcpy(c.times_min, times, n * sizeof *times);
    return c;
}

static void rules_give_reason_codes(void **state)
{
    (void)state;
    bt_config c = continuous();
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_OK);
    c.interval_s = 124u; /* 60 s warm-up + 60 s averaging + 5 s margin = 125 */
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_INTERVAL_TOO_SHORT);
    c.interval_s = 125u;
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_OK);
    c.first_time = NOW - 1u;
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_FIRST_IN_PAST);
    c = continuous();
    c.count = 0;
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_BAD_COUNT);
    c = continuous();
    c.warmup_s = 0;
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_BAD_TIMING);
    c = continuous();
    c.latitude_e6 = 90000001;
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_BAD_SITE);
    c = continuous();
    c.mode = 7;
    assert_int_equal(bt_config_validate(&c, NOW), BT_CFG_BAD_MODE);

    const uint16_t good[] = {0, 360, 720, 1080};
    bt_config t = timed(4, good);
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_OK);
    const uint16_t dup[] = {100, 100};
    t = timed(2, dup);
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_TIMES_UNORDERED);
    const uint16_t unordered[] = {300, 200};
    t = timed(2, unordered);
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_TIMES_UNORDERED);
    const uint16_t close[] = {100, 102};
    t = timed(2, close);
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_TIMES_TOO_CLOSE);
    const uint16_t wrap[] = {1, 1439};
    t = timed(2, wrap); /* 23:59 and 00:01 next day are 2 min apart */
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_TIMES_TOO_CLOSE);
    const uint16_t late[] = {1440};
    t = timed(1, late);
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_TIME_OUT_OF_DAY);
    t = timed(0, good);
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_NO_TIMES);
    t = timed(4, good);
    t.n_times = 25;
    assert_int_equal(bt_config_validate(&t, NOW), BT_CFG_TOO_MANY_TIMES);
}

static void schedules_give_due_times(void **state)
{
    (void)state;
    bt_config c = continuous();
    uint32_t due = 0;
    assert_int_equal(bt_schedule_next(&c, 0, NOW, &due), 0);
    assert_int_equal(due, NOW + 600u);
    assert_int_equal(bt_schedule_next(&c, 3, NOW, &due), 0);
    assert_int_equal(due, NOW + 600u + 900u);
    assert_int_equal(bt_schedule_next(&c, 3, NOW + 5000u, &due), 0);
    assert_int_equal(due, NOW + 5000u); /* late: at once */
    assert_int_equal(bt_schedule_next(&c, 10, NOW, &due), -1);

    const uint16_t times[] = {60, 720};
    bt_config t = timed(2, times);
    uint32_t midnight = 20000u * 86400u;
    assert_int_equal(bt_schedule_next(&t, 0, midnight + 10u, &due), 0);
    assert_int_equal(due, midnight + 3600u);
    assert_int_equal(bt_schedule_next(&t, 1, midnight + 3601u, &due), 0);
    assert_int_equal(due, midnight + 43200u);
    assert_int_equal(bt_schedule_next(&t, 2, midnight + 43201u, &due), 0);
    assert_int_equal(due, midnight + 86400u + 3600u); /* repeats the next day */
}

static void config_bytes_round_trip(void **state)
{
    (void)state;
    const uint16_t times[] = {5, 65, 125};
    bt_config a = timed(3, times), b;
    a.latitude_e6 = -33868800;
    a.longitude_e6 = 151209300;
    a.altitude_cm = -4200;
    a.rtd_offset_mc = -150;
    a.rtd_gain_ppm = 1000420;
    uint8_t raw[BT_CONFIG_SIZE];
    bt_config_encode(&a, raw);
    assert_int_equal(bt_config_decode(raw, &b), 0);
    assert_memory_equal(&a, &b, sizeof a);
    raw[0] = 9;
    assert_int_equal(bt_config_decode(raw, &b), -1);
}

static xmem_sim nvm;

static void settings_survive_a_cut_during_every_save(void **state)
{
    (void)state;
    for (uint32_t cut = 1; cut <= 6; cut++) {
        const bt_xmem *mem = xmem_sim_init(&nvm, 1024u, 128u, cut);
        bt_settings_store st;
        bt_settings s, back;
        assert_int_equal(bt_settings_load(&st, mem, &s), 1); /* blank: defaults */
        assert_int_equal(s.cfg.warmup_s, 60);
        uint32_t saved_serial = 0;
        xmem_sim_cut_after(&nvm, cut);
        for (uint32_t n = 1; n <= 6; n++) {
            s.serial = n;
            if (bt_settings_save(&st, &s) != 0) {
                break;
            }
            saved_serial = n;
        }
        xmem_sim_power_on(&nvm);
        int blank = bt_settings_load(&st, mem, &back);
        if (saved_serial == 0) {
            assert_int_equal(blank, 1);
        } else {
            assert_int_equal(blank, 0);
            assert_int_equal(back.serial, saved_serial); /* the last completed save */
        }
        back.serial = 77;
        assert_int_equal(bt_settings_save(&st, &back), 0);
        assert_int_equal(bt_settings_load(&st, mem, &s), 0);
        assert_int_equal(s.serial, 77);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rules_give_reason_codes),
        cmocka_unit_test(schedules_give_due_times),
        cmocka_unit_test(config_bytes_round_trip),
        cmocka_unit_test(settings_survive_a_cut_during_every_save),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
