"""Adaptive time steps on the 30000 rpm spin-down to rest (decks/scenarios/
nedo_spindown_30k_fast.toml; README "Adaptive time stepping").

Independent answers: the fixed-step run of the same deck (dt 1e-5 s) over the first 3 s
(the drop, the race spin-up, rolling), and, over the whole run to rest, the torque balance
through the races and the closed-form stop time for rolling races
(tests/test_spindown_30k.py: `_check_rolling_balance`, 1 %).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.test_spindown_30k import SCEN, _check_rolling_balance, _run

RPM = math.pi / 30
FIRST_3S = '[analyses.transient]\nt_end = "3 s"\noutput_stride = 8\n'


@pytest.fixture(scope="module")
def first_3s(tmp_path_factory: pytest.TempPathFactory):  # noqa: ANN201
    fixed = _run(SCEN / "nedo_spindown_30k.toml", tmp_path_factory.mktemp("f"), FIRST_3S)[2]
    fast = _run(SCEN / "nedo_spindown_30k_fast.toml", tmp_path_factory.mktemp("a"), FIRST_3S)[2]
    return fixed, fast


@pytest.mark.slow
def test_adaptive_first_3s_agree_with_the_fixed_step(first_3s) -> None:  # noqa: ANN001
    """What the adaptivity changes on the drop and the race spin-up (measured 2026-12-18):
    peak forces -2.2 % / +0.2 % (659.8 / 605.0 N against 674.7 / 604.0 N; the fixed step
    at 4e-5 s gives -2.8 %), the first contact one step later (5.19 vs 5.18 ms), the same
    motion class and whirl, friction impulse, final speed, race speed and temperature to
    0.05 %, contact time 0.6 %; 3.7x fewer steps (81 107). Episode counts are NOT the same
    (31/30 against 22/17: chatter at the bottom counted differently; fixed steps of 5e-6,
    2e-5 and 4e-5 s give 22/22, 29/25 and 32/27), nor the settle time (0.25 / 0.27 s
    against 0.23 / 0.20 s; fixed steps: 0.20 to 0.40 s)."""
    f, a = first_3s
    assert f.status == a.status == "ok" and a.t_reached == pytest.approx(3.0, abs=1e-12)
    assert a.dt_changes > 10 and a.step_ratio_time[-1] > 2.5  # mostly at dt_max 4e-5 s
    assert a.steps * 3 < f.steps
    np.testing.assert_allclose(a.peak_force, f.peak_force, rtol=0.03)
    np.testing.assert_allclose(a.first_contact, f.first_contact, rtol=0, atol=2e-5)
    assert a.motion == f.motion and np.array_equal(a.whirl_direction, f.whirl_direction)
    assert a.friction_impulse == pytest.approx(f.friction_impulse, rel=5e-4)
    assert a.final_speed == pytest.approx(f.final_speed, rel=1e-5)
    np.testing.assert_allclose(a.race_speed_max, f.race_speed_max, rtol=1e-3)
    np.testing.assert_allclose(a.temperature_max, f.temperature_max, rtol=1e-3)
    np.testing.assert_allclose(a.contact_time, f.contact_time, rtol=0.01)
    assert abs(a.energy_residual) < 1e-6 and abs(f.energy_residual) < 1e-6


@pytest.mark.long
def test_adaptive_spindown_to_rest_on_the_torque_balance(tmp_path: Path) -> None:
    """The whole spin-down (~2.5 min of CPU for ~252 s simulated): to rest on the races'
    torque balance and the closed-form stop time (1 %), energy audit closed, the verdict
    of the fixed-step deck (race speed only), rolling/settled at the end, and the six
    rattling phases of the fixed-step run (81-147 s, 9500-4450 rpm: README "Adaptive time
    stepping"), the last ending after 145 s (dt_max 8e-5 s misses the three below
    5600 rpm and settles at 111 s)."""
    model, d, r, h = _run(SCEN / "nedo_spindown_30k_fast.toml", tmp_path)
    _check_rolling_balance(model, r, h, 30000 * RPM)
    assert r.verdict == "fail"
    assert all("race speed" in x for x in r.verdict_reasons)
    assert r.motion == ("rolling/settled", "rolling/settled")
    assert abs(r.energy_residual) < 1e-6
    assert r.step_ratio_time[-1] > 0.8 * r.t_reached  # most of it at dt_max
    assert r.steps < 0.3 * r.t_reached / d.analyses.transient.dt
    assert np.all(r.settle_time > 145.0)  # the last rattling phase (fixed step: 147.4 s)
    assert np.all(r.episodes > 1400)  # fixed step: 1551 / 1541
