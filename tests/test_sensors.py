import numpy as np

from boretrace.sim.probe import random_probe


def test_inverse_undoes_forward_model():
    rng = np.random.default_rng(0)
    probe = random_probe(rng)
    f = rng.normal(0, 5, (50, 3))
    w = rng.normal(0, 15, (50, 3))
    assert np.allclose(probe.specific_force(probe.accel_output(f)), f, atol=1e-12)
    assert np.allclose(probe.angular_rate(probe.gyro_output(w, f), f), w, atol=1e-10)


def test_g_sensitivity_is_per_standard_g():
    probe = random_probe(np.random.default_rng(1))
    f = np.array([9.80665, 0.0, 0.0])
    drift = probe.gyro_drift_deg_h(f) - probe.gyro_bias_deg_h
    assert np.allclose(drift, probe.gyro_g_sensitivity_deg_h_per_g[:, 0])
