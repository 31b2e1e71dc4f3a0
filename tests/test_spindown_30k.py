"""The full spin-downs from 30 000 rpm and from the 50 000 rpm maximum
(decks/scenarios/nedo_spindown_30k.toml, nedo_spindown_50k.toml) and the findings on the
earlier 30 000 rpm divergence (the speed correction) and on the earlier 50 000 rpm Newton
failure (the transposed Newton block) (README "Spin-down").

Independent answers for the spin-down to rest on rolling races: the rotor's speed drop
against the torque the races take, sum_b (R / R_r) [J_r w_b,end + int (T0_r tanh(w_b) +
c_r w_b) dt] (the race equations integrated over the recorded race speeds, not the
kernel's friction torque) plus the rotor drag and windage, 1 %; the time to stop in
closed form for rolling races, J_tot dOmega/dt = -(a + b Omega + c Omega^2) with
a = T0 + 2 T0_r, b = 2 c_r, c = c2, J_tot = J + 2 J_r, 1 %.
"""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from rotordrop_cli.analyses.transient import driver, solve_transient
from rotordrop_cli.deck import load_deck
from rotordrop_cli.model import compile_model
from rotordrop_cli.results.stream import HistoryWriter

SCEN = Path(__file__).resolve().parent.parent / "decks" / "scenarios"
RPM = math.pi / 30
C0 = 10e3  # N, decks/nedo.toml [assessment.ratings]
J_R, T0_R, C_R = 2.7e-5, 0.02, 3e-5  # the decks' races
T0, C2 = 0.02, 1e-7  # rotor drag and windage


def _run(path: Path, tmp_path: Path, extra: str = ""):  # noqa: ANN202
    if extra:
        p = tmp_path / "variant.toml"
        p.write_text(f'extends = "{path}"\n{extra}')
        path = p
    d = load_deck(path).deck
    model = compile_model(d)
    f = h5py.File(tmp_path / "run.h5", "w", driver="core", backing_store=False)
    hist = HistoryWriter(f.create_group("h"), model.n_stations, len(model.aux_bearings), 0)
    r = solve_transient(model, d.analyses.transient, hist, None, d.assessment)
    return model, d, r, f["h"]


@pytest.mark.parametrize("name", ["nedo_spindown_30k", "nedo_spindown_50k"])
def test_decks_are_rotating_race_spindowns_with_thermal(name: str) -> None:
    d = load_deck(SCEN / f"{name}.toml").deck
    tr = d.analyses.transient
    start = {"nedo_spindown_30k": 30000, "nedo_spindown_50k": 50000}[name]
    assert tr.speed.kind == "coastdown" and tr.speed.start == pytest.approx(start * RPM)
    assert tr.stop_speed == pytest.approx(300 * RPM)
    numerics = {"nedo_spindown_30k": ("newmark", 0.01), "nedo_spindown_50k": ("newmark", 0.01)}
    assert (tr.method, tr.speed_tolerance) == numerics[name]
    for a in d.aux_bearings:
        assert a.race is not None and a.race.inertia == J_R
        assert a.race.drag_torque == T0_R and a.race.drag_viscous == C_R
    assert d.assessment.thermal is not None and d.assessment.max_temperature == 150.0


def _check_rolling_balance(model, r, h, w0: float) -> None:  # noqa: ANN001
    assert r.status == "ok" and "stopped" in r.message, r.message
    J = model.mass_properties.polar
    t, w, race = h["time"][:], h["speed"][:], h["race_speed"][:]
    assert t[-1] == r.t_reached
    # bookkeeping (round-off) and the independent balance through the races (1 %)
    assert J * (w0 - r.final_speed) == pytest.approx(r.friction_impulse + r.drag_impulse, 1e-9)
    races = sum(
        J_R * race[-1, b] + np.trapezoid(T0_R * np.tanh(race[:, b]) + C_R * race[:, b], t)
        for b in range(2)
    )  # R_r = R: the race radius defaults to the contact radius
    drag = np.trapezoid(T0 * np.sign(w) + C2 * w * np.abs(w), t)
    assert J * (w0 - r.final_speed) == pytest.approx(races + drag, rel=0.01)
    # closed-form stop time for rolling races (1 %)
    jt, a, b, c = J + 2 * J_R, T0 + 2 * T0_R, 2 * C_R, C2
    s = math.sqrt(4 * a * c - b * b)

    def f(x: float) -> float:
        return 2 / s * math.atan((2 * c * x + b) / s)

    assert r.t_reached == pytest.approx(jt * (f(w0) - f(r.final_speed)), rel=0.01)


@pytest.mark.long
def test_30k_spindown_reaches_rest_on_the_torque_balance(tmp_path: Path) -> None:
    """252.7 s simulated (~15 min of wall on 2 shared cores): to rest, on the balance; the
    verdict is a fail on the race speed only (29700 rpm against the assumed grease limit
    24000 rpm), every other criterion met (peaks below C0, rolling/settled at the end,
    temperature below 150 degC)."""
    model, d, r, h = _run(SCEN / "nedo_spindown_30k.toml", tmp_path)
    _check_rolling_balance(model, r, h, 30000 * RPM)
    assert 240 < r.t_reached < 265
    assert r.verdict == "fail"
    assert all("race speed" in x and "limiting speed 24000 rpm" in x for x in r.verdict_reasons)
    assert np.all(r.peak_force < C0)
    assert r.motion == ("rolling/settled", "rolling/settled")
    assert "motion at the end" in r.verdict_checked
    assert np.all(r.temperature_max > d.assessment.thermal.ambient)
    assert np.all(r.temperature_max < d.assessment.max_temperature)
    assert abs(r.energy_residual) < 1e-3


# --- the finding: the earlier 30000 rpm divergence is the speed-tolerance correction ---
FIXED_30K = (
    '[analyses.transient]\nt_end = "3 s"\nmethod = "newmark"\nstop_speed = "300 rpm"\n'
    'speed = { kind = "coastdown", start = "30000 rpm", drag_constant = "0.02 N*m", '
    "drag_quadratic = 1e-7 }\n"
)


@pytest.mark.slow
def test_fine_speed_tolerance_keeps_the_30k_coast_calm(tmp_path: Path) -> None:
    """Fixed races, newmark dt 1e-5, speed_tolerance 1e-3: no whirl in 3 s, resting load,
    the energy audit closed (README: residual -5.9e-6)."""
    _, _, r, _ = _run(SCEN / "nedo_spindown.toml", tmp_path, FIXED_30K + "speed_tolerance = 1e-3\n")
    assert r.status == "ok" and r.t_reached == pytest.approx(3.0)
    assert np.all(r.window_force_max < 300.0)
    assert abs(r.energy_residual) < 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("tol", [0.01, 0.05])
def test_corrected_speed_tolerance_keeps_the_30k_coast_calm(tmp_path: Path, tol: float) -> None:
    """The fixed-point pass of the speed correction (kernels/newmark.py, every tolerance
    since the spin-down finding) closes the energy audit at the default 1 % and at 5 %:
    calm for 3 s like the 1e-3 run (README 'Spin-down')."""
    _, _, r, _ = _run(
        SCEN / "nedo_spindown.toml", tmp_path, FIXED_30K + f"speed_tolerance = {tol}\n"
    )
    assert r.status == "ok" and r.t_reached == pytest.approx(3.0)
    assert np.all(r.window_force_max < 300.0)
    assert abs(r.energy_residual) < 1e-4


@pytest.mark.slow
def test_predictor_alone_creates_energy_in_the_30k_coast(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The finding: with the correction at the predicted state only (no fixed-point pass)
    the 1 % coast creates energy in a high-frequency shaft mode and diverges ~2.1 s after
    the drop in a backward whirl (energy residual ~0.5-1)."""
    monkeypatch.setattr(driver, "CORRECTOR", 0)
    _, _, r, _ = _run(SCEN / "nedo_spindown.toml", tmp_path, FIXED_30K + "speed_tolerance = 0.01\n")
    assert r.status == "diverged" and 1.5 < r.t_reached < 3.0
    assert abs(r.energy_residual) > 0.2


# --- from 50000 rpm (README "Spin-down"): the drop overloads the bearings; the audit closes ---
FIRST_50K = '[analyses.transient]\nt_end = "0.2 s"\n'


def _check_50k_drop(model, r) -> None:  # noqa: ANN001
    """Both bearings above C0, located in the verdict, with the coast-down bookkeeping
    exact."""
    assert r.verdict == "fail"
    assert np.all(r.peak_force > C0)
    for a in model.aux_bearings:
        assert any(
            x.startswith(f"{a.name}: peak force") and "C0 = 10000 N" in x for x in r.verdict_reasons
        )
    J = model.mass_properties.polar
    assert J * (50000 * RPM - r.final_speed) == pytest.approx(
        r.friction_impulse + r.drag_impulse, rel=1e-9
    )


@pytest.mark.slow
def test_50k_drop_overloads_the_bearings_with_the_energy_audit_closed(tmp_path: Path) -> None:
    """The deck's first 0.2 s (newmark, 1 %, corrected engine): no Newton failure, peaks of
    ~27-32 kN at both bearings at ~0.12 s (3 x C0), the energy audit closed (measured
    -5e-7 over 1 s; it was 0.1-0.4 with the transposed Newton block)."""
    model, _, r, _ = _run(SCEN / "nedo_spindown_50k.toml", tmp_path, FIRST_50K)
    assert r.status == "ok" and r.t_reached == pytest.approx(0.2)
    _check_50k_drop(model, r)
    assert np.all((r.peak_time > 0.1) & (r.peak_time < 0.15))
    assert abs(r.energy_residual) < 1e-5


@pytest.mark.slow
def test_transposed_newton_block_is_caught_by_the_state_check(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The finding of 2026-12-18: with the Newton block at the contact DOFs transposed
    (Hss = H[:, s], the engine before that fix; K_eff is unsymmetric through Omega G) the
    converged forces were those of a slightly wrong journal position; the 50k runs created
    energy through the contacts (0.1-0.4 of the energy moved, re-evaluating the forces at
    the state) and failed Newton at 0.64 s. The engine now keeps the converged iterate's
    forces and checks that the state is the Newton solution (|q_s - u| <= 4 x tolerance,
    kernels/newmark.py GAP_FACTOR): the transposed block fails that check at nearly every
    impact step, which is halved (measured 13 633 halvings in the first 50 ms against none
    with the right block), and no energy is created."""
    from rotordrop_cli.analyses.transient import operators

    first = '[analyses.transient]\nt_end = "0.05 s"\n'
    for sub in ("ok", "bad"):
        (tmp_path / sub).mkdir()
    _, _, ok, _ = _run(SCEN / "nedo_spindown_50k.toml", tmp_path / "ok", first)
    built = operators.implicit_operators

    def transposed(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        op = built(*args, **kwargs)
        return op._replace(Hss=np.ascontiguousarray(op.Hss.T))

    monkeypatch.setattr(operators, "implicit_operators", transposed)
    _, _, bad, _ = _run(SCEN / "nedo_spindown_50k.toml", tmp_path / "bad", first)
    assert ok.halvings < 100 and bad.halvings > 1000
    assert abs(ok.energy_residual) < 1e-8 and abs(bad.energy_residual) < 1e-8


@pytest.mark.long
def test_50k_spindown_reaches_rest_on_the_torque_balance(tmp_path: Path) -> None:
    """272.5 s simulated (~50 min of wall on 2 loaded cores; README 'Spin-down'): to rest,
    on the balance through the races (1 %) and the closed-form stop time (1 %), the audit
    closed (measured -1.8e-7); the verdict a fail on the drop/whirl peaks above C0 (both
    bearings, within the first 10 s) and the race speed, rolling/settled at the end."""
    model, d, r, h = _run(SCEN / "nedo_spindown_50k.toml", tmp_path)
    _check_rolling_balance(model, r, h, 50000 * RPM)
    assert 260 < r.t_reached < 285
    _check_50k_drop(model, r)
    assert np.all(r.peak_time < 10.0)
    assert any("race speed" in x and "limiting speed 24000 rpm" in x for x in r.verdict_reasons)
    assert r.motion == ("rolling/settled", "rolling/settled")
    assert np.all(r.temperature_max < d.assessment.max_temperature)
    assert abs(r.energy_residual) < 1e-5
