/* PT100 resistance <-> temperature by the Callendar-Van Dusen equation (IEC 60751). */
#ifndef BT_RTD_H
#define BT_RTD_H

#define BT_CVD_A 3.9083e-3
#define BT_CVD_B (-5.775e-7)
#define BT_CVD_C (-4.183e-12)
#define BT_PT100_R0 100.0

/* R(T) in ohms for T in degC (the standard's forward equation). */
double bt_rtd_resistance(double r0, double t_c);

/* T in degC from R: exact quadratic inversion at and above 0 degC; below, Newton
 * iteration on the full equation (at most 8 steps, converged to 1e-9 degC). */
double bt_rtd_temperature(double r0, double r_ohm);

#endif
