"""The second-generation transient engine: speed-dependent supports that follow the speed,
the one-step contract (rollback of a failed trial step, exact output grid, halved sub-steps
off the output), RK4 sub-steps from the current contact tangent, and the energy audit.

Independent answers: the static equilibrium (analyses/static.py, a different code path) of a
twin deck with the bearing coefficients frozen at each speed; the same run at a tighter
refactorization tolerance; bit-for-bit state comparison around a forced Newton failure; the
implicit scheme against RK4; the energy balance, exact for average-acceleration Newmark on a
linear system.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import beam_deck
from test_transient import DISK, flexible_deck, linear_deck, run

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.analyses.static import static_equilibrium
from rotordrop_cli.analyses.transient import driver
from rotordrop_cli.deck import parse_deck
from rotordrop_cli.deck.loader import DeckError
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.model.dofs import Y
from rotordrop_cli.model.rotor import compile_model

RPM = 2 * math.pi / 60
W_MAX = 20000 * RPM
K_LOW, K_HIGH = 1e5, 1e8  # N/m at 0 and 20 000 rpm


def _bearings(k: str, c: float = 600.0) -> str:
    """Bearings k at both ends, and a pure damper at the disk (the bending mode of the disk
    on the shaft is otherwise undamped when the bearings are stiff)."""
    ends = "".join(
        f'\n[[bearings]]\nname = "b{s}"\nstation = {s}\n{k}\ncxx = {c}\ncyy = {c}\n' for s in (1, 5)
    )
    return ends + '\n[[bearings]]\nname = "damper"\nstation = 3\ncxx = 2000.0\ncyy = 2000.0\n'


def _table(tr: str) -> str:
    k = f"speeds = [0.0, {W_MAX!r}]\nkxx = [{K_LOW}, {K_HIGH}]\nkyy = [{K_LOW}, {K_HIGH}]"
    return beam_deck(0.5, 0.05, 4, extra=DISK + _bearings(k) + tr)


def _rundown(tol: float):  # noqa: ANN202
    """20 000 -> 0 rpm over 1.5 s, held to 2 s, on bearings of 1e8 -> 1e5 N/m."""
    tr = (
        "\n[analyses.transient]\nt_end = 2.0\ndt = 2e-4\noutput_stride = 5\n"
        f'speed = {{ kind = "linear", start = {W_MAX!r}, end = 0.0, duration = 1.5 }}\n'
        f"speed_tolerance = {tol}\n"
        # a quasi-static run-down: the 1.3 kHz shaft mode is not resolved, and need not be
        "\n[assessment]\nallow_coarse_dt = true\n"
    )
    return run(_table(tr))


def _static_sag(k: float) -> float:
    """Disk sag from the static analysis of a twin deck with constant bearings k."""
    deck = beam_deck(0.5, 0.05, 4, extra=DISK + _bearings(f"kxx = {k!r}\nkyy = {k!r}"))
    model = compile_model(deck)
    q, _ = static_equilibrium(model)
    return float(q[model.dofs.node(model.node_of(3), Y)])


@pytest.fixture(scope="module")
def rundowns():  # noqa: ANN201
    return _rundown(0.01), _rundown(0.001)


def test_rundown_sag_follows_the_speed_dependent_bearings(rundowns) -> None:  # noqa: ANN001
    """The disk sag tracks the quasi-static sag (bearings k(Omega) in series with the shaft)
    from 6 um to 874 um (the frozen-coefficient engine ended at the 20 000 rpm sag)."""
    (model, res, h), _ = rundowns
    assert res.status == "ok" and res.factorizations > 50
    assert_follows_the_static_sag(h)
    assert _static_sag(K_LOW) < -8e-4 and _static_sag(K_HIGH) > -7e-6


def assert_follows_the_static_sag(h) -> None:  # noqa: ANN001
    """The disk sag of a run-down history against the static sag at 90 ... 5 % of the
    speed (1 %), and settled on the soft bearings at the end (1e-4)."""
    t, y = h.t[:], h.x[:, 2, 1]
    for frac in (0.9, 0.5, 0.2, 0.05):
        i = int(np.argmin(np.abs(t - 1.5 * (1 - frac))))
        k = K_LOW + frac * (K_HIGH - K_LOW)
        # quasi-static lag ~ (c/k)(dk/dt)/k; measured 3e-7, 4e-5, 2e-4, 4e-3 of the sag
        assert y[i] == pytest.approx(_static_sag(k), rel=1e-2)
    # held at 0 rpm for 0.5 s (zeta 0.3 at 1e5 N/m): settled on the soft bearings
    assert y[-1] == pytest.approx(_static_sag(K_LOW), rel=1e-4)


def test_rundown_does_not_depend_on_the_speed_tolerance(rundowns) -> None:  # noqa: ANN001
    """1 % and 0.1 % refactorization tolerance: the same sag history within 1e-4 of its
    range (the change since the factorization is applied at the predicted state)."""
    (_, r1, h1), (_, r2, h2) = rundowns
    assert r2.factorizations > 3 * r1.factorizations
    y1, y2 = h1.x[:, 2, 1], h2.x[:, 2, 1]
    assert np.array_equal(h1.t[:], h2.t[:])
    assert np.abs(y1 - y2).max() <= 1e-4 * np.ptp(y1)


def test_rundown_energy_balance_with_speed_dependent_bearings(rundowns) -> None:  # noqa: ANN001
    """The bearings' stiffness change does work (in w_bearings); the balance still closes."""
    (_, res, _), _ = rundowns
    e = dict(zip(res.energy_terms, res.energy, strict=True))
    assert abs(res.energy_residual) < 1e-3
    assert e["w_bearings"] != 0.0


def test_rundown_at_5_percent_with_the_corrector(rundowns, monkeypatch) -> None:  # noqa: ANN001
    """Above 1 % the speed/support correction is evaluated at the solved state (a fixed-point
    pass): at 5 % the sag history is that of 0.1 % within 1e-6 of its range (measured 6e-8;
    1 % with the predictor: 3.6e-7) with a quarter of the 1 % factorizations, and the energy
    balance closes 100x better than with the predictor alone at 5 % (1e-9 vs 3.6e-7)."""
    (_, r1, _), (_, r2, h2) = rundowns
    _, r5, h5 = _rundown(0.05)
    assert r5.status == "ok" and r5.factorizations < r1.factorizations / 3
    y2, y5 = h2.x[:, 2, 1], h5.x[:, 2, 1]
    assert np.abs(y5 - y2).max() <= 1e-6 * np.ptp(y2)
    monkeypatch.setattr(driver, "CORRECTOR", 0)
    _, rp, _ = _rundown(0.05)
    assert abs(r5.energy_residual) < 1e-8
    assert abs(r5.energy_residual) < 0.01 * abs(rp.energy_residual)


@pytest.mark.slow
def test_nedo_rundown_at_5_percent_with_the_corrector() -> None:
    """The issue's case: the NEDO 1 s run-down (30000 -> 20000 rpm through impacts) diverged
    at 3 % with the predictor; with the fixed-point pass 5 % ends ok, its energy balance
    closes to 1e-5 (1 % with the predictor: 4.8e-3) and the peak contact forces are those
    of 1 % within 1e-4 (chaotic rub: the histories drift apart at 2.5e-3 of the clearance)."""
    from rotordrop_cli.deck.loader import load_deck

    deck = load_deck(Path(__file__).parent.parent / "decks" / "nedo.toml").deck
    model = compile_model(deck)
    tr = deck.analyses.transient
    from rotordrop_cli.analyses.transient import solve_transient

    r1 = solve_transient(model, tr.model_copy(update={"t_end": 1.0, "speed_tolerance": 0.01}))
    r5 = solve_transient(model, tr.model_copy(update={"t_end": 1.0, "speed_tolerance": 0.05}))
    assert r5.status == "ok" and r5.factorizations < r1.factorizations / 3
    assert abs(r5.energy_residual) < 1e-5
    np.testing.assert_allclose(r5.peak_force, r1.peak_force, rtol=1e-4)


def test_speed_tolerance_range_is_validated() -> None:
    tr = '\n[analyses.transient]\nt_end = 0.01\nspeed = { kind = "constant", speed = 1.0 }\n'
    _table(tr + "speed_tolerance = 0.05\n")
    with pytest.raises(DeckError, match="speed_tolerance"):
        _table(tr + "speed_tolerance = 0.06\n")


# --------------------------------------------------------------------------- output grid
def _run_with(deck: object, **options: object):  # noqa: ANN202
    tr = deck.analyses.transient.model_copy(update=options)  # type: ignore[attr-defined]
    analyses = deck.analyses.model_copy(update={"transient": tr})  # type: ignore[attr-defined]
    return run(deck.model_copy(update={"analyses": analyses}))  # type: ignore[attr-defined]


def test_output_times_are_exact_grid_times_and_halved_steps_stay_off_the_output(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The steps ending at 201, 202 and 501 dt (201 and 501 carry a stride-3 output row)
    are forced to fail once and are halved: every output row is still at t = k stride dt
    exactly, one row per stride (none from the half steps), t_end is reached exactly."""
    forced = {200, 201, 500}
    real = sk.implicit_chunk

    def chunk(*args):  # noqa: ANN002, ANN202
        cfg = args[11]
        if cfg.stride > 0 and cfg.k0 in forced:
            forced.discard(cfg.k0)
            return real(*args[:11], cfg._replace(max_iter=0), *args[12:])
        return real(*args)

    monkeypatch.setattr(sk, "implicit_chunk", chunk)
    monkeypatch.setattr(driver, "CHUNK", 1)
    _, res, h = _run_with(flexible_deck(t_end=0.01), output_stride=3)
    dt, n = 1e-5, 1000
    assert res.status == "ok" and res.halvings == 3 and res.steps == n
    t = h.t[:]
    assert np.array_equal(t, (np.arange(len(t)) * 3) * dt)
    assert len(t) == n // 3 + 1
    assert res.t_reached == n * dt


# --------------------------------------------------------------------------- rollback
FC_DECK = (Path(__file__).parent / "decks" / "fc_rotor.toml").read_text()


def test_amb_event_is_rolled_back_when_its_step_is_halved(monkeypatch: pytest.MonkeyPatch):
    """Power loss at t_n + 0.3 dt. The step from t_n is forced to fail (no Newton iteration):
    the state after the failed call equals the state before bit for bit (event index and
    powered flags included); of the two half steps, the event acts from the nearest one,
    t_n + dt/2, not half a step early."""
    dt = 2e-5
    k_ev = 1000
    te = (k_ev + 0.3) * dt
    text = FC_DECK.replace('drop = { time = "10 s", ambs = [] }', f"drop = {{ time = {te!r} }}")
    text = text.replace('t_end = "0.2 s"', 't_end = "0.03 s"')
    deck = parse_deck(text)
    real = sk.implicit_chunk
    seen: dict[str, object] = {"forced": 0, "sub_powered": []}

    def chunk(*args):  # noqa: ANN002, ANN202
        st, cfg = args[0], args[11]
        t_n = cfg.t_base + cfg.k0 * cfg.dt
        if cfg.stride > 0 and cfg.k0 == k_ev and not seen["forced"]:
            before = st.buf.copy()
            code = real(*args[:11], cfg._replace(max_iter=0), *args[12:])
            seen["forced"] = 1
            seen["code"] = code
            seen["same"] = np.array_equal(before, st.buf)
            return code
        code = real(*args)
        if cfg.stride == 0 and t_n >= k_ev * dt - 1e-15:
            seen["sub_powered"].append(st.amb[:, 2].copy())  # type: ignore[union-attr]
        return code

    monkeypatch.setattr(sk, "implicit_chunk", chunk)
    monkeypatch.setattr(driver, "CHUNK", 1)
    model = compile_model(deck)
    res = driver.solve_transient(model, deck.analyses.transient)
    assert seen["code"] == sk.NEWTON_FAILED and seen["same"]
    assert res.status == "ok" and res.halvings == 1
    powered = seen["sub_powered"]
    assert len(powered) == 2  # type: ignore[arg-type]
    assert np.all(powered[0] == 1.0) and np.all(powered[1] == 0.0)  # type: ignore[index]


# --------------------------------------------------------------------------- RK4
def _stiff_deck(method: str, dt: float) -> object:
    text = "".join(
        f'\n[[aux_bearings]]\nname = "a{s}"\nstation = {s}\nclearance = 1e-6\n'
        "contact_radius = 0.025\ndamping = 50.0\nmu = 0.0\n"
        'contact = { kind = "power_law", terms = [{ k = 1e18, a = 3.0 }] }\n'
        for s in (1, 2)
    )
    tr = (
        f'\n[analyses.transient]\nt_end = 0.004\ndt = {dt!r}\nmethod = "{method}"\n'
        'output_stride = 1\nspeed = { kind = "constant", speed = 0.0 }\n'
        "divergence_factor = 100.0\n"
        "loads = [{ station = 1, fy = -5000.0, ramp = 0.002 },"
        " { station = 2, fy = -5000.0, ramp = 0.002 }]\n"
    )
    return beam_deck(0.2, 0.05, 1, extra=text + tr)


def test_rk4_substeps_follow_the_contact_tangent(monkeypatch: pytest.MonkeyPatch) -> None:
    """A 10 kN load ramped in over 2 ms presses the rotor into cubic contacts (tangent
    3 k d^2 ~ 9e8 N/m each, far above the tangent near first touch): RK4 asks for more
    sub-steps than its
    linear part needs, stays stable and agrees with Newmark at a fine step; with the
    sub-step cap at 2 the run stops with a clear error instead of a fake divergence."""
    model = compile_model(_stiff_deck("rk4", 1e-4))
    n = model.n_dof
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(model.M, model.K), 0 * model.M]])
    n_lin = max(1, math.ceil(np.abs(np.linalg.eigvals(A)).max() * 1e-4 / 2.5))
    _, r4, _ = run(_stiff_deck("rk4", 1e-4))
    _, rn, _ = run(_stiff_deck("newmark", 5e-6))
    assert r4.status == "ok" and r4.rk4_substeps > n_lin
    # peak force within 1 % (RK4 at 1e-4 s / sub-steps vs Newmark at 5e-6 s)
    np.testing.assert_allclose(r4.peak_force, rn.peak_force, rtol=1e-2)
    monkeypatch.setattr(driver, "MAX_RK4_SUBSTEPS", n_lin)
    with pytest.raises(AnalysisError, match="too stiff for rk4"):
        run(_stiff_deck("rk4", 1e-4))


# --------------------------------------------------------------------------- energy audit
def test_energy_audit_closes_to_round_off_on_a_linear_rotor() -> None:
    """Average-acceleration Newmark on a linear rotor (bearing damping, imbalance, constant
    speed 2000 rad/s, gravity): the discrete balance is exact, residual < 1e-9 relative;
    the damping dissipated (< 0) and the imbalance worked (> 0)."""
    bearings = (
        '\n[[bearings]]\nname = "b1"\nstation = 1\nkxx = 1e7\nkyy = 2e7\ncxx = 300\ncyy = 300\n'
        '\n[[bearings]]\nname = "b2"\nstation = 5\nkxx = 1.5e7\nkyy = 1e7\ncxx = 200\n'
    )
    deck = linear_deck(
        dt=1e-4,
        t_end=0.1,
        speed='{ kind = "constant", speed = 2000.0 }',
        bearings=bearings,
        imbalance="\n[[imbalances]]\nstation = 3\namount = 2e-4\n",
    )
    _, res, _ = run(deck)
    e = dict(zip(res.energy_terms, res.energy, strict=True))
    assert abs(res.energy_residual) < 1e-9
    assert e["w_bearings"] < 0 and e["w_unbalance"] > 0


def test_energy_audit_through_impacts() -> None:
    """Drop at 2000 rad/s with friction and contact damping (two-layer contact): residual
    < 1e-9 of the energy moved (measured 1.5e-11, round-off and the Newton tolerance; it
    was 9e-7 while the Newton block at the contact DOFs was the transpose of K_eff^-1, see
    the next test). Friction on the spinning shaft feeds the lateral motion (drawn from
    the spin), so the contact term's sign is not fixed."""
    _, res, _ = run(flexible_deck(t_end=0.02))
    e = dict(zip(res.energy_terms, res.energy, strict=True))
    assert res.impacts.sum() > 0 and e["w_contact"] != 0.0
    assert abs(res.energy_residual) < 1e-9


def test_newton_block_is_the_inverse_of_the_unsymmetric_effective_matrix() -> None:
    """Hss[i, j] = K_eff^-1[s_i, s_j] (dense inverse, independent of the banded solves) at
    speed, where Omega G makes K_eff unsymmetric: the x-y cross terms at a bearing then
    change sign under transposition (with the transpose the 50000 rpm spin-down created
    energy through its contacts, README 'Spin-down')."""
    from rotordrop_cli.analyses.transient import operators, setup
    from rotordrop_cli.model.dofs import X

    deck = flexible_deck()
    model = compile_model(deck)
    w, h = 5000.0, 1e-5
    active = [False] * len(model.ambs)
    ls = setup.linear_system(model, active, w)
    sup = setup.support_tables(model, active, w)[0]
    s = np.array([model.dofs.node(model.node_of(a.station), c) for a in model.aux_bearings
                  for c in (X, Y)])  # fmt: skip
    op = operators.implicit_operators(ls, s, h, 0.25, 0.5, w, 0.0, sup)
    keff = ls.K + 2.0 / h * (ls.C + w * ls.G) + 4.0 / h**2 * ls.M
    ref = np.linalg.inv(keff)[np.ix_(s, s)]
    asym = np.abs(ref - ref.T).max()
    assert asym > 1e-4 * np.abs(ref).max()  # the test can tell the transpose apart
    assert np.abs(op.Hss - ref).max() < 1e-9 * asym
    np.testing.assert_allclose(op.HsT[:, s], ref.T, rtol=0, atol=1e-9 * asym)


def test_energy_audit_shows_wilson_numerical_dissipation() -> None:
    """Wilson-theta 1.4 dissipates numerically: the residual is no longer at round-off."""
    _, res, _ = run(linear_deck(dt=2e-3, t_end=0.4, method="wilson"))
    assert res.energy_residual < -1e-6


def test_a_failing_static_analysis_is_an_error_not_silently_no_preloads() -> None:
    """One AMB only: the static analysis (AMBs holding the rotor centred) is singular. The
    AMB preloads need it even for a centred start: an AnalysisError, not empty preloads."""
    start = FC_DECK.index('[[ambs]]\nname = "B"')
    end = FC_DECK.index("[[", start + 5)
    text = (FC_DECK[:start] + FC_DECK[end:]).replace('initial = "static"', 'initial = "centred"')
    deck = parse_deck(text)
    with pytest.raises(AnalysisError):
        driver.solve_transient(compile_model(deck), deck.analyses.transient)


def test_rk4_follows_the_speed_dependent_bearings_as_newmark_does() -> None:
    """A faster run-down (0.5 s): RK4 applies the coefficient change inside every stage, a
    code path of its own; both agree to 1e-3 of the sag range (measured 6e-5)."""

    def deck(method: str):  # noqa: ANN202
        tr = (
            f"\n[analyses.transient]\nt_end = 0.6\ndt = 1e-4\noutput_stride = 10\n"
            f'method = "{method}"\n'
            f'speed = {{ kind = "linear", start = {W_MAX!r}, end = 0.0, duration = 0.5 }}\n'
        )
        return _table(tr)

    _, rn, hn = run(deck("newmark"))
    _, r4, h4 = run(deck("rk4"))
    yn, y4 = hn.x[:, 2, 1], h4.x[:, 2, 1]
    assert rn.status == r4.status == "ok"
    assert np.abs(yn - y4).max() <= 1e-3 * np.ptp(yn)
    assert y4[-1] == pytest.approx(_static_sag(K_LOW), rel=1e-3)
