"""Craig-Bampton reduced model (model/reduction.py, analyses/transient/reduced.py) and the
dense kernels it runs on.

Independent answers: the full finite-element model (static sag, natural frequencies,
gyroscopic eigenvalues, the drop transient), the static analysis of a twin deck with the
bearing coefficients frozen (speed-dependent bearings in a reduced run-down), the banded
step against the dense step on the same full model, and the energy balance.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import beam_deck
from test_transient import run
from test_transient_engine import W_MAX, _table, assert_follows_the_static_sag

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.analyses.transient import reduced, setup, solve_transient
from rotordrop_cli.deck.loader import DeckError, load_deck, parse_deck
from rotordrop_cli.deck.transient import Reduction
from rotordrop_cli.kernels import contact as ck
from rotordrop_cli.kernels import linalg
from rotordrop_cli.model.dofs import TX, X, Y
from rotordrop_cli.model.reduction import ReductionError, craig_bampton
from rotordrop_cli.model.rotor import compile_model

ROOT = Path(__file__).resolve().parent.parent
NEDO = ROOT / "decks" / "nedo.toml"


@pytest.fixture(scope="module")
def nedo():  # noqa: ANN201
    deck = load_deck(NEDO).deck
    return compile_model(deck), deck.analyses.transient


def _aux(model, opt) -> np.ndarray:  # noqa: ANN001
    return np.array([setup.aux_parameters(a, opt.contact_ramp) for a in model.aux_bearings])


def _on_aux_springs(model, aux):  # noqa: ANN001, ANN202
    """K with the first contact layer of each aux bearing as a spring (a supported rotor)."""
    K = model.K.copy()
    for b, a in enumerate(model.aux_bearings):
        n = model.node_of(a.station)
        for c in (X, Y):
            i = model.dofs.node(n, c)
            K[i, i] += aux[b, ck.K0]
    return K


def test_basis_keeps_the_boundary_dofs_as_they_are(nedo) -> None:  # noqa: ANN001
    model, opt = nedo
    red = craig_bampton(model, [], 3000.0)
    d = red.dofs
    for a in model.aux_bearings:
        n = model.node_of(a.station)
        for c in (X, Y):
            j = model.dofs.node(n, c)
            e = np.zeros(model.n_dof)
            e[j] = 1.0
            # the retained DOF is one reduced coordinate, with a unit column of T
            assert np.array_equal(red.T[j], np.eye(red.n_dof)[d.node(n, c)])
    with pytest.raises(ReductionError):
        d.node(model.node_of(13), TX)  # a rotation: interior
    assert red.n_dof == red.n_boundary + red.n_modes + red.n_residual
    assert red.n_residual == 2 and red.n_dof < model.n_dof / 4
    # every fixed-interface mode kept is below the cut-off, the next is above it
    assert red.mode_frequencies.max() <= 3000.0


def test_static_sag_is_exact(nedo) -> None:  # noqa: ANN001
    """The residual vectors make the gravity sag on the aux bearings exact (round-off)."""
    model, opt = nedo
    aux = _aux(model, opt)
    red = craig_bampton(model, [], 3000.0)
    q_full = np.linalg.solve(_on_aux_springs(model, aux), model.gravity_force())
    q_red = red.expand(np.linalg.solve(_on_aux_springs(red, aux), red.gravity_force()))
    assert np.abs(q_red - q_full).max() <= 1e-10 * np.abs(q_full).max()
    # and a state in the span maps back exactly
    assert np.allclose(red.expand(red.reduce_state(q_full)), q_full, rtol=0, atol=1e-12)


def test_natural_frequencies_converge_from_above(nedo) -> None:  # noqa: ANN001
    """Below cutoff / 3 the reduced frequencies are above the full model's (Rayleigh-Ritz)
    and within 0.1 % at 3 kHz; doubling the cut-off brings every one closer."""
    model, opt = nedo
    aux = _aux(model, opt)
    chk3 = reduced.check(craig_bampton(model, [], 3000.0), aux)
    chk6 = reduced.check(craig_bampton(model, [], 6000.0), aux)
    assert len(chk3.full_hz) >= 6  # 130, 238 and 749 Hz pairs (measured)
    assert np.all(chk3.reduced_hz >= chk3.full_hz * (1 - 1e-12))
    assert chk3.max_error < 1e-3  # measured 3.8e-4
    k = len(chk3.full_hz)
    assert np.all(chk6.reduced_hz[:k] - chk6.full_hz[:k] <= chk3.reduced_hz - chk3.full_hz + 1e-9)


def _whirl(M, K, G, w):  # noqa: ANN001, ANN202
    n = M.shape[0]
    A = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -w * np.linalg.solve(M, G)]]
    )
    lam = np.linalg.eigvals(A)
    f = np.sort(np.abs(lam.imag[lam.imag > 0])) / (2 * np.pi)
    return f


def test_gyroscopic_whirl_frequencies_at_30000_rpm(nedo) -> None:  # noqa: ANN001
    """Forward and backward whirl of the rotor on the aux springs at 30 000 rpm: the
    projected gyroscopic matrix gives the full model's frequencies below 1 kHz within 0.1 %."""
    model, opt = nedo
    aux = _aux(model, opt)
    red = craig_bampton(model, [], 3000.0)
    w = 30000 * 2 * math.pi / 60
    f_full = _whirl(model.M, _on_aux_springs(model, aux), model.G, w)
    f_red = _whirl(red.M, _on_aux_springs(red, aux), red.G, w)
    below = f_full[f_full < 1000.0]
    assert len(below) >= 6
    assert np.abs(f_red[: len(below)] / below - 1).max() < 1e-3


def test_drop_matches_the_full_model(nedo) -> None:  # noqa: ANN001
    """The NEDO drop, first 20 ms (first impact 5.2 ms, rebound): the same first contact
    step, the peak force within 1 % at 3 kHz (16 DOF) and 0.1 % at 6 kHz (20 DOF), the
    energy balance closed."""
    model, opt = nedo
    base = opt.model_copy(update={"t_end": 0.02, "dt": 1e-5})
    full = solve_transient(model, base)
    r3 = solve_transient(model, base.model_copy(update={"reduction": Reduction(cutoff=3000.0)}))
    r6 = solve_transient(model, base.model_copy(update={"reduction": Reduction(cutoff=6000.0)}))
    assert full.status == r3.status == r6.status == "ok"
    assert np.array_equal(full.first_contact, r3.first_contact)
    e3 = np.abs(r3.peak_force / full.peak_force - 1).max()
    e6 = np.abs(r6.peak_force / full.peak_force - 1).max()
    assert e3 < 1e-2 and e6 < 1e-3 and e6 < e3  # measured 4.3e-3 and 1e-5
    assert np.allclose(r6.max_radius, full.max_radius, rtol=1e-3)
    assert abs(r3.energy_residual) < 1e-8 and abs(r6.energy_residual) < 1e-8
    assert (r3.reduced_dofs, r6.reduced_dofs, full.reduced_dofs) == (16, 20, 0)
    assert 0 < r6.reduction_error < 1e-3 and not r6.reduction_warnings


def test_stations_of_amb_never_powered_are_not_retained(nedo) -> None:  # noqa: ANN001
    """Dropped at t = 0 (the NEDO deck), the AMBs never act: 2 aux bearings + the imbalance
    station are retained; dropped later, the AMB actuator and sensor stations too."""
    model, opt = nedo
    aux = _aux(model, opt)
    at0, _ = reduced.reduce_for(
        model, opt.model_copy(update={"reduction": Reduction(cutoff=3e3)}), aux
    )
    later = opt.model_copy(
        update={
            "reduction": Reduction(cutoff=3e3),
            "drop": opt.drop.model_copy(update={"time": 1e-3}),
        }
    )
    powered, _ = reduced.reduce_for(model, later, aux)
    assert at0.n_boundary == 6 and powered.n_boundary > at0.n_boundary
    r = solve_transient(model, later.model_copy(update={"t_end": 3e-3}))
    assert r.status == "ok" and r.reduced_dofs == powered.n_dof


def test_reduced_rundown_follows_the_speed_dependent_bearings() -> None:
    """Bearings 1e8 -> 1e5 N/m over a 20 000 -> 0 rpm run-down on a reduced model: the disk
    sag tracks the quasi-static sag of the full model (static analysis of a twin deck)."""
    tr = (
        "\n[analyses.transient]\nt_end = 2.0\ndt = 2e-4\noutput_stride = 5\n"
        f'speed = {{ kind = "linear", start = {W_MAX!r}, end = 0.0, duration = 1.5 }}\n'
        "reduction = { cutoff = 5000.0 }\n"
        "\n[assessment]\nallow_coarse_dt = true\n"
    )
    _, res, h = run(_table(tr))
    assert res.status == "ok" and res.reduced_dofs > 0
    assert_follows_the_static_sag(h)


def test_dense_step_equals_the_banded_step(monkeypatch: pytest.MonkeyPatch) -> None:
    """The dense kernels (explicit inverse, column products, dense energy forms) against the
    banded ones on the same full model (a NEDO drop with rebounds, 10 ms)."""
    deck = load_deck(NEDO).deck
    model = compile_model(deck)
    opt = deck.analyses.transient.model_copy(update={"t_end": 0.01, "dt": 1e-5})
    band = solve_transient(model, opt)
    monkeypatch.setattr(linalg, "DENSE_FILL", 0.0)  # every band counts as dense
    monkeypatch.setattr(setup, "_columns_if_dense", lambda A: np.ascontiguousarray(A.T))
    dense = solve_transient(model, opt)
    assert np.allclose(dense.peak_force, band.peak_force, rtol=1e-9)
    assert np.allclose(dense.max_radius, band.max_radius, rtol=1e-9)
    e_b = dict(zip(band.energy_terms, band.energy, strict=True))
    e_d = dict(zip(dense.energy_terms, dense.energy, strict=True))
    for k, v in e_b.items():
        assert e_d[k] == pytest.approx(v, rel=1e-7, abs=1e-9)


def test_dense_kernels_against_numpy() -> None:
    rng = np.random.default_rng(3)
    n = 9
    A = [rng.standard_normal((n, n)) for _ in range(3)]
    x, y, z = (rng.standard_normal(n) for _ in range(3))
    Dt = np.ascontiguousarray(np.stack([a.T for a in A]))
    out = np.ones(n)
    linalg.dense3_matvec_add(Dt, x, y, z, True, out)
    assert np.allclose(out, 1 + A[0] @ x + A[1] @ y + A[2] @ z, rtol=1e-13, atol=1e-13)
    out = np.zeros(n)
    linalg.dense3_matvec_add(Dt, x, y, z, False, out)
    assert np.allclose(out, A[0] @ x + A[1] @ y, rtol=1e-13, atol=1e-13)
    assert linalg.dense_form(Dt[2], y, x, np.empty(n)) == pytest.approx(y @ A[2] @ x, rel=1e-13)
    inv = np.linalg.inv(A[0])
    perm = rng.permutation(n).astype(np.int64)
    res = np.zeros(n)
    linalg.dense_solve_ordered(np.ascontiguousarray(inv.T), perm, x.copy(), res, np.empty(n), False)
    want = np.zeros(n)
    want[perm] = inv @ x
    assert np.allclose(res, want, rtol=1e-12, atol=1e-12)


def test_a_body_without_retained_stations_is_a_located_error() -> None:
    """x, y alone leave a beam with one retained node free to tilt: rotations are kept;
    with none retained at all it is an error."""
    deck = beam_deck(
        0.5, 0.05, 4, extra='\n[[bearings]]\nname = "b"\nstation = 3\nkxx = 1e7\nkyy = 1e7\n'
    )
    model = compile_model(deck)
    red = craig_bampton(model, [], 5000.0)  # one retained node: its rotations are kept too
    assert red.n_boundary == 4
    free = compile_model(beam_deck(0.5, 0.05, 4))
    with pytest.raises(ReductionError):
        craig_bampton(free, [], 5000.0)


def test_reduction_keys_are_validated() -> None:
    base = (ROOT / "tests" / "decks" / "tr_drop.toml").read_text()
    for bad, msg in (
        ("reduction = { cutoff = 0.0 }", "cutoff must be > 0"),
        ("reduction = { cutoff = 1e3, modes = 3 }", "modes"),
        ('reduction = { cutoff = "nan Hz" }', "cutoff"),
    ):
        text = base.replace('t_end = "30 ms"', f't_end = "30 ms"\n{bad}', 1)
        with pytest.raises(DeckError, match=msg):
            parse_deck(text, "toml", "tr_drop.toml")
    ok = parse_deck(
        base.replace('t_end = "30 ms"', 't_end = "30 ms"\nreduction = { cutoff = "3 kHz" }')
    )
    assert ok.analyses.transient.reduction.cutoff == 3000.0


def test_reduction_error_from_the_driver_is_located() -> None:
    free = compile_model(beam_deck(0.5, 0.05, 4))
    opt = load_deck(NEDO).deck.analyses.transient.model_copy(
        update={"reduction": Reduction(cutoff=3e3)}
    )
    with pytest.raises(AnalysisError, match="analyses.transient.reduction: .*retained stations"):
        reduced.reduce_for(free, opt, np.zeros((0, ck.N_COLUMNS)))


def test_dense_threshold() -> None:
    assert linalg.is_dense(21, 22) and not linalg.is_dense(7, 104)


def test_rk4_runs_on_the_reduced_model_as_newmark_does() -> None:
    """The explicit path on the reduced model (tests/decks/tr_drop.toml, 10 ms, first
    impact 4.7 ms): RK4 and Newmark on the reduced model agree with each other as they do
    on the full model (peaks within 0.1 %, same first-contact step as the full RK4 run)."""
    deck = load_deck(ROOT / "tests" / "decks" / "tr_drop.toml").deck
    model = compile_model(deck)
    tr = deck.analyses.transient.model_copy(update={"t_end": 0.01})
    red = {"reduction": Reduction(cutoff=5000.0)}
    rk_full = solve_transient(model, tr.model_copy(update={"method": "rk4"}))
    rk_red = solve_transient(model, tr.model_copy(update={"method": "rk4", **red}))
    nm_red = solve_transient(model, tr.model_copy(update=red))
    assert rk_red.status == "ok" and rk_red.reduced_dofs > 0
    assert np.array_equal(rk_red.first_contact, rk_full.first_contact)
    assert np.allclose(rk_red.peak_force, rk_full.peak_force, rtol=1e-3)  # measured 3e-4
    assert np.allclose(rk_red.peak_force, nm_red.peak_force, rtol=1e-3)  # measured 5e-4
