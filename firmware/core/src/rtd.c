/* Callendar-Van Dusen forward and inverse. */
#include "bt/rtd.h"

#include <math.h>

double bt_rtd_resistance(double r0, double t_c)
{
    double poly = 1.0 + BT_CVD_A * t_c + BT_CVD_B * t_c * t_c;
    if (t_c < 0.0) {
        poly += BT_CVD_C * (t_c - 100.0) * t_c * t_c * t_c;
    }
    return r0 * poly;
}

double bt_rtd_temperature(double r0, double r_ohm)
{
    double ratio = r_ohm / r0;
    /* quadratic root of B t^2 + A t + (1 - R/R0) = 0, the branch through t = 0 */
    double disc = BT_CVD_A * BT_CVD_A - 4.0 * BT_CVD_B * (1.0 - ratio);
    double t = (-BT_CVD_A + sqrt(disc > 0.0 ? disc : 0.0)) / (2.0 * BT_CVD_B);
    if (ratio >= 1.0) {
        return t;
    }
    for (int i = 0; i < 8; i++) {
        double f = bt_rtd_resistance(r0, t) - r_ohm;
        double df = r0 * (BT_CVD_A + 2.0 * BT_CVD_B * t +
                          BT_CVD_C * (4.0 * t * t * t - 300.0 * t * t));
        double step = f / df;
        t -= step;
        if (fabs(step) < 1e-9) {
            break;
        }
    }
    return t;
}
