"""The arming plan: times, energy and storage against the tool's battery and memory."""

from boretrace.device.messages import Config
from boretrace.device.plan import make_plan, measurement_times

NOW = 1_800_000_000


def test_continuous_times_energy_and_storage():
    cfg = Config("continuous", first_time=NOW + 600, interval_s=300, count=100)
    plan = make_plan(cfg, NOW, capacity=510, records=0, battery_wh=30.0)
    assert plan.times[0] == NOW + 600 and plan.times[-1] == NOW + 600 + 99 * 300
    # 100 × (60 s warm-up + 60 s averaging) × 6 W = 72 kJ = 20 Wh, plus sleeping/awake
    assert 72_000 < plan.energy_j < 72_000 + 100
    assert plan.ok
    short = make_plan(cfg, NOW, capacity=510, records=0, battery_wh=19.0)
    assert any("Wh" in w for w in short.warnings)
    full = make_plan(cfg, NOW, capacity=510, records=450, battery_wh=30.0)
    assert any("only 60 free records" in w for w in full.warnings)


def test_timed_mode_repeats_daily():
    cfg = Config("timed", times_min=(60, 720))
    day = NOW - NOW % 86400
    times = measurement_times(cfg, day + 30, days=2)
    assert times == [day + 3600, day + 43200, day + 86400 + 3600, day + 86400 + 43200]
