"""The unassisted spin-down (decks/scenarios/nedo_spindown.toml): stop speed, torque balance,
output thinning.

Independent answers: the speed drop from the torque balance J dOmega = -(sum mu N R + T0 +
c2 Omega^2) dt with the full-rate normal-force impulse of each contact (not the kernel's
friction torque) and the drag integrated over the recorded speed; the time to stop in
closed form with the mean contact forces,
t = J / sqrt(T c2) [atan(Omega_0 sqrt(c2 / T)) - atan(Omega_stop sqrt(c2 / T))].
"""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from rotordrop_cli.analyses.transient import solve_transient
from rotordrop_cli.deck import DeckError, load_deck
from rotordrop_cli.model import compile_model
from rotordrop_cli.results.stream import HistoryWriter

DECK = Path(__file__).resolve().parent.parent / "decks" / "scenarios" / "nedo_spindown.toml"
RPM = math.pi / 30
MU, R = 0.1, 0.0198  # decks/nedo.toml: friction coefficient, contact radius (both bearings)
T0, C2 = 0.02, 1e-7  # the spin-down deck's bearing drag and windage

# shortened variant: 6000 rpm, a light flywheel (J 5e-4 kg m^2): stops in ~0.55 s; at the
# default speed_tolerance 1 % (its 40x faster decel would refactor ~3000 times at the deck's
# 1e-3; the balance checks here do not depend on it)
FAST = """
[analyses.transient]
t_end = "2 s"
speed_tolerance = 0.01
speed = { kind = "coastdown", start = "6000 rpm", drag_constant = "0.02 N*m", \
drag_quadratic = 1e-7, polar_inertia = "5e-4 kg*m^2" }
"""
# event_window = 0: the stride rule alone (event rows: tests/test_event_rows.py)
THIN = 'output_stride_after = { time = "0.1 s", stride = 100, event_window = 0 }\n'


def _run(tmp_path: Path, extra: str, name: str = "case"):  # noqa: ANN202
    path = tmp_path / f"{name}.toml"
    path.write_text(f'extends = "{DECK}"\n{extra}')
    d = load_deck(path).deck
    model = compile_model(d)
    f = h5py.File(tmp_path / f"{name}.h5", "w", driver="core", backing_store=False)
    hist = HistoryWriter(f.create_group("h"), model.n_stations, len(model.aux_bearings), 0)
    r = solve_transient(model, d.analyses.transient, hist, None, d.assessment)
    return model, d.analyses.transient, r, f["h"]


def _drag(w: np.ndarray) -> np.ndarray:
    return T0 * np.sign(w) + C2 * w * np.abs(w)


def _check_balance(J: float, w0: float, opt, r, h) -> None:  # noqa: ANN001
    """The speed drop against the torque balance, the time to stop in closed form."""
    assert r.status == "ok", r.message
    assert "stopped" in r.message
    w_stop = opt.stop_speed
    assert abs(r.final_speed) < w_stop
    # the step before was above the stop speed: the drop over one step is below 1e-3 w_stop
    assert abs(r.final_speed) > w_stop * (1 - 1e-3)
    t, w = h["time"][:], h["speed"][:]
    assert t[-1] == r.t_reached  # the last row is the stop
    # bookkeeping: the speed moved by exactly the accumulated torque impulses (roundoff)
    assert J * (w0 - r.final_speed) == pytest.approx(r.friction_impulse + r.drag_impulse, 1e-9)
    # friction from the normal-force impulses (sliding on a fixed race: T = mu N R), drag
    # integrated over the recorded (smooth) speed: the brief's 1 %
    friction = MU * R * float(np.sum(r.impulse))
    drag = float(np.trapezoid(_drag(w), t))
    assert J * (w0 - r.final_speed) == pytest.approx(friction + drag, rel=0.01)
    assert drag == pytest.approx(r.drag_impulse, rel=1e-3)
    # time to stop, closed form with the mean friction torque over the run: 1 %
    T = friction / r.t_reached + T0
    a = math.sqrt(C2 / T)
    t_stop = J / math.sqrt(T * C2) * (math.atan(w0 * a) - math.atan(w_stop * a))
    assert r.t_reached == pytest.approx(t_stop, rel=0.01)


def test_short_spindown_stops_on_the_torque_balance(tmp_path: Path) -> None:
    _, opt, r, h = _run(tmp_path, FAST)
    _check_balance(5e-4, 6000 * RPM, opt, r, h)
    assert 0.4 < r.t_reached < 0.7
    # the final window is measured back from the actual end (the stop), not from t_end
    assert r.window[1] == r.t_reached
    assert 0.1 <= r.window[1] - r.window[0] <= 0.1 + 0.025 + 2000 * 1e-5 + 1e-9
    assert "motion at the end" in r.verdict_checked


def test_final_window_of_a_stopped_run_matches_its_rows(tmp_path: Path) -> None:
    """Window figures of a spin-down that stops early, against the full-rate rows
    (output_stride 1) over [t_stop - duration, t_stop]: peak force, contact share, mean
    radius, whirl turns (unwrapped journal angle)."""
    _, _, r, h = _run(tmp_path, FAST + "output_stride = 1\n")
    t = h["time"][:]
    t0, t1 = r.window
    m = (t > t0 + 1e-12) & (t <= t1 + 1e-12)
    assert m.sum() == pytest.approx((t1 - t0) / 1e-5, abs=1)
    for b, st in enumerate((7, 20)):
        f = np.hypot(h["force_x"][:, b], h["force_y"][:, b])
        assert r.window_force_max[b] == pytest.approx(f[m].max(), rel=1e-12)
        assert r.contact_fraction[b] == pytest.approx(h["contact"][:, b][m].mean(), abs=1e-9)
        xy = h["displacement"][:, st - 1, :]
        radius = np.hypot(xy[:, 0], xy[:, 1])
        assert r.final_radius[b] == pytest.approx(radius[m].mean(), rel=1e-6)
        i0 = int(np.flatnonzero(m)[0]) - 1  # the row at the window start
        ang = np.unwrap(np.arctan2(xy[i0:, 1], xy[i0:, 0])[: m.sum() + 1])
        turns = (ang[-1] - ang[0]) / (2 * np.pi)
        assert r.window_whirl_turns[b] == pytest.approx(turns, abs=1e-6)


def test_thinning_keeps_the_statistics_bit_identical(tmp_path: Path) -> None:
    """Output thinning changes the rows only: every full-rate figure is bit-identical."""
    _, _, full, hf = _run(tmp_path, FAST, "full")
    _, _, thin, ht = _run(tmp_path, FAST + THIN, "thin")
    for name in (
        "t_reached", "final_speed", "peak_force", "peak_time", "impulse", "contact_time",
        "friction_energy", "friction_impulse", "drag_impulse", "episodes", "max_radius",
        "temperature_max", "energy", "steps", "whirl_ratio",
    ):  # fmt: skip
        a, b = np.asarray(getattr(full, name)), np.asarray(getattr(thin, name))
        np.testing.assert_array_equal(a, b, err_msg=name)
    tf, tt = hf["time"][:], ht["time"][:]
    assert len(tt) < 0.3 * len(tf)  # 1000 rows to 0.1 s, then one per ms (10x fewer)
    # rows before the switch are the same; after it every 100th step (a subset)
    idx = np.searchsorted(tf, tt)
    np.testing.assert_array_equal(tf[idx], tt)
    np.testing.assert_array_equal(hf["displacement"][:][idx], ht["displacement"][:])
    after = tt[(tt > 0.1 + 1e-9) & (tt < tt[-1])]
    assert np.allclose(np.diff(after), 100 * 1e-5, rtol=0, atol=1e-9)


def test_stop_speed_without_it_runs_to_t_end(tmp_path: Path) -> None:
    _, _, r, _ = _run(tmp_path, FAST.replace('"2 s"', '"0.1 s"'))
    assert r.status == "ok"
    assert r.t_reached == pytest.approx(0.1)
    assert "not reached" in r.message


@pytest.mark.parametrize(
    ("value", "words"),
    [('"0 rpm"', "stop_speed must be > 0"), ('"40000 rpm"', "must be below the start speed")],
)
def test_stop_speed_is_validated(tmp_path: Path, value: str, words: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(f'extends = "{DECK}"\n[analyses.transient]\nstop_speed = {value}\n')
    with pytest.raises(DeckError, match=words):
        load_deck(path)


def test_thinning_time_is_validated(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(
        f'extends = "{DECK}"\n[analyses.transient]\n'
        'output_stride_after = { time = "-1 s", stride = 10 }\n'
    )
    with pytest.raises(DeckError, match="time must be >= 0"):
        load_deck(path)


@pytest.mark.slow
def test_full_spindown_from_5000_rpm(tmp_path: Path) -> None:
    """The deck as written: 17.8 simulated seconds from 5000 to 300 rpm, thinned output."""
    model, opt, r, h = _run(tmp_path, "")
    _check_balance(model.mass_properties.polar, 5000 * RPM, opt, r, h)
    assert 15.0 < r.t_reached < 20.0
    assert h["time"].shape[0] < 100_000


@pytest.mark.parametrize(
    ("status", "residual", "verdict"),
    [("ok", 0.0, "pass"), ("ok", 5e-6, "pass"), ("ok", 0.02, "inconclusive"),
     ("diverged", 0.9, "fail")],
)  # fmt: skip
def test_energy_created_by_the_numerics_never_passes(
    status: str, residual: float, verdict: str
) -> None:
    """One settled bearing, every criterion met: the energy-audit residual decides. Above
    ENERGY_LIMIT an ok run is inconclusive (the motion may be numerical), a diverged run
    stays a fail and says its divergence may be numerical."""
    from rotordrop_cli.analyses.transient.verdict import (
        ENERGY_LIMIT,
        Severity,
        Window,
        drop_verdict,
    )
    from rotordrop_cli.deck.assessment import Assessment, Rating

    one, z = np.ones(1), np.zeros(1)
    w = Window(0.1, z, one, z, 1e-4 * one, z, 100 * one, 90 * one, 110 * one, 100 * one, z)
    sev = Severity(100 * one, 2 * one, one, 200 * one, np.zeros((1, 3)), z, z, z, z, z, z,
                   z.astype(int), z, z)  # fmt: skip
    motion = ("diverged",) if status == "diverged" else ("rolling/settled",)
    v = drop_verdict(
        status, ("a1",), motion, sev, w, [Rating(static_load=1e4)], Assessment(),
        200 * one, z, z.astype(bool), z, residual,
    )  # fmt: skip
    assert v.verdict == verdict
    energy = [x for x in v.reasons if x.startswith("energy audit")]
    assert bool(energy) == (residual > ENERGY_LIMIT)
    if energy:
        assert "speed_tolerance" in energy[0]
