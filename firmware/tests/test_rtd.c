/* Callendar-Van Dusen against IEC 60751 table values, and the MAX31865 driver against
 * the simulated converter (quantisation, thresholds, wiring faults, a dead bus). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <cmocka.h>

#include "bt/max31865.h"
#include "bt/rtd.h"
#include "max31865_sim.h"

static void cvd_matches_iec60751_table(void **state)
{
    (void)state;
    /* IEC 60751 Pt100 table, ohm */
    const double t[] = {-200.0, -100.0, 0.0, 100.0, 200.0, 300.0, 400.0};
    const double r[] = {18.52, 60.26, 100.00, 138.51, 175.86, 212.05, 247.09};
    for (int i = 0; i < 7; i++) {
        assert_true(fabs(bt_rtd_resistance(100.0, t[i]) - r[i]) < 0.006);
        assert_true(fabs(bt_rtd_temperature(100.0, r[i]) - t[i]) < 0.02);
    }
}

static void inversion_is_exact_over_the_range(void **state)
{
    (void)state;
    for (double tc = -200.0; tc <= 850.0; tc += 0.37) {
        double back = bt_rtd_temperature(100.0, bt_rtd_resistance(100.0, tc));
        assert_true(fabs(back - tc) < 1e-6);
    }
}

static max31865_sim chip;

static void delay(void *ctx, uint32_t ms)
{
    (void)ctx;
    (void)ms;
}

static bt_max31865 device(void)
{
    bt_max31865 d = {&chip, max31865_sim_transfer, delay, 430.0, 100.0, false, true};
    return d;
}

static void reads_temperature_to_quantisation(void **state)
{
    (void)state;
    max31865_sim_init(&chip, 430.0);
    bt_max31865 dev = device();
    assert_int_equal(bt_max31865_init(&dev), 0);
    for (double tc = 0.0; tc <= 300.0; tc += 12.5) {
        chip.rtd_ohm = bt_rtd_resistance(100.0, tc);
        bt_rtd_reading r = bt_max31865_read(&dev);
        assert_int_equal(r.faults, 0);
        /* one ADC count is 430/32768 ohm = ~0.034 degC; truncation biases low */
        assert_true(r.temperature_c <= tc + 1e-9 && r.temperature_c > tc - 0.04);
    }
    assert_int_equal(chip.regs[0] & MAX31865_VBIAS, 0); /* bias off after reading */
}

static void faults_are_reported_not_converted(void **state)
{
    (void)state;
    const uint8_t wiring[] = {BT_RTD_FAULT_REFIN_LO, BT_RTD_FAULT_RTDIN_LO, BT_RTD_FAULT_VOLTAGE};
    for (int i = 0; i < 3; i++) {
        max31865_sim_init(&chip, 430.0);
        bt_max31865 dev = device();
        assert_int_equal(bt_max31865_init(&dev), 0);
        chip.rtd_ohm = 150.0;
        chip.inject = wiring[i];
        bt_rtd_reading r = bt_max31865_read(&dev);
        assert_true(r.faults & wiring[i]);
        assert_int_equal(chip.regs[7], 0); /* status cleared after reading it */
    }
    max31865_sim_init(&chip, 430.0);
    bt_max31865 dev = device();
    assert_int_equal(bt_max31865_init(&dev), 0);
    chip.inject = BT_RTD_FAULT_HIGH; /* open RTD: full-scale code */
    assert_true(bt_max31865_read(&dev).faults & BT_RTD_FAULT_HIGH);
    chip.inject = 0;
    chip.rtd_ohm = bt_rtd_resistance(100.0, 450.0); /* above the rated range */
    assert_true(bt_max31865_read(&dev).faults & BT_RTD_FAULT_HIGH);
    chip.rtd_ohm = bt_rtd_resistance(100.0, 20.0);
    assert_int_equal(bt_max31865_read(&dev).faults, 0);
    chip.fail_bus = 1;
    assert_int_equal(bt_max31865_read(&dev).faults, BT_RTD_FAULT_BUS);
    assert_int_equal(bt_max31865_init(&dev), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cvd_matches_iec60751_table),
        cmocka_unit_test(inversion_is_exact_over_the_range),
        cmocka_unit_test(reads_temperature_to_quantisation),
        cmocka_unit_test(faults_are_reported_not_converted),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
