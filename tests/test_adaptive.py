"""Adaptive time stepping (deck ``adaptive``; README "Adaptive time stepping").

Independent answers: the closed form of the Zienkiewicz-Xie estimate, the fixed-step run
(an adaptive run whose step never grows is the fixed-step run bit for bit; the time at each
step size adds up to the run), the grid (every step ends on t = k dt, output rows on the
stride grid), impacts at dt, and checkpoint resume bit-identical to the uninterrupted
adaptive run. The accuracy against fixed dt 1e-5 on the 30000 rpm spin-down's first
seconds is tests/test_spindown_30k.py (slow).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

import rotordrop_cli as rd
from rotordrop_cli.analyses.transient.grid import ratio_fit as _ratio_fit
from rotordrop_cli.deck import DeckError, parse_deck
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.kernels.contact import N_COLUMNS, RACE_J, RACE_R

ROOT = Path(__file__).resolve().parent.parent
TR_DROP = ROOT / "tests" / "decks" / "tr_drop.toml"
ADAPTIVE = 'adaptive = { dt_max = "80 us" }'


def _deck(folder: Path, *lines: str) -> Path:
    """The small drop deck with these [analyses.transient] lines."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "tr.toml"
    p.write_text(f'extends = "{TR_DROP}"\n[analyses.transient]\n' + "\n".join(lines) + "\n")
    return p


def _deck_error(extra: str, t_end: str = "30 ms") -> str:
    text = TR_DROP.read_text().replace('t_end = "30 ms"', f't_end = "{t_end}"') + extra
    with pytest.raises(DeckError) as exc:
        parse_deck(text, "toml", "bad.toml")
    return str(exc.value)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            'adaptive = { dt_max = "30 us" }',
            "must be dt (1e-05 s) times 2, 4, 8, 16, 32 or 64 (got 3)",
        ),
        ('adaptive = { dt_max = "10 us" }', "(got 1)"),
        ('adaptive = { dt_max = "1.28 ms" }', "(got 128)"),
        ('adaptive = { dt_max = "80 us" }\nmethod = "wilson"', "needs method = 'newmark'"),
        ('adaptive = { dt_max = "80 us", tolerance = 0 }', "adaptive.tolerance"),
        ('adaptive = { dt_max = "80 us", tolerance = nan }', "adaptive.tolerance"),
        ('adaptive = { dt_max = "80 us", calm_steps = 0 }', "adaptive.calm_steps"),
    ],
)
def test_bad_adaptive_settings_are_located_errors(extra: str, message: str) -> None:
    err = _deck_error(extra + "\n")
    assert "analyses.transient" in err and message in err
    assert "\n" not in err.strip()


def test_dt_max_longer_than_the_run_is_an_error() -> None:
    err = _deck_error('adaptive = { dt_max = "640 us" }\n', t_end="0.5 ms")
    assert "longer than t_end" in err


def test_ratio_fit_keeps_steps_on_the_grid_and_rows_on_the_stride() -> None:
    assert _ratio_fit(8, 0, 1000, 8) == 8
    assert _ratio_fit(8, 4, 1000, 8) == 4  # k = 4: a step of 8 would leave the grid of 8
    assert _ratio_fit(8, 16, 5, 8) == 4  # 5 grid steps left in the chunk or phase
    assert _ratio_fit(8, 0, 1000, 10) == 2  # stride 10: 2 divides it, 4 and 8 neither
    assert _ratio_fit(8, 0, 1000, 1000) == 8
    assert _ratio_fit(8, 0, 1000, 2) == 8  # a multiple of the stride: a row every step
    assert _ratio_fit(1, 3, 1, 7) == 1


def test_local_error_is_the_zienkiewicz_xie_estimate() -> None:
    d = sk.dims(6, 0, 2, 1, 0)
    st, bk = sk.new_state(d), sk.new_state(d)
    st.a[:] = [1.0, 2.0, 30.0, -4.0, 5.0, 6.0]
    bk.a[:] = [0.0, 0.0, 0.0, 4.0, 0.0, 0.0]
    s_dofs = np.array([1, 3], dtype=np.int64)  # journals: |da| = 2 and 8 (not DOF 2's 30)
    dt = 4e-5
    aux = np.zeros((1, N_COLUMNS))  # a fixed race: no race term
    assert sk.local_error(st, bk, s_dofs, aux, 0.25, dt) == pytest.approx(
        dt * dt / 12 * 8, rel=1e-15
    )
    assert sk.local_error(st, bk, s_dofs, aux, 1 / 6, dt) == pytest.approx(0.0, abs=1e-30)
    aux[0, RACE_J], aux[0, RACE_R] = 1e-5, 0.02  # a rotating race: backward Euler's error
    st.race_a[0], bk.race_a[0] = 5e3, -1e3
    e_race = 0.5 * dt * dt * 0.02 * 6e3
    assert e_race > dt * dt / 12 * 8
    assert sk.local_error(st, bk, s_dofs, aux, 0.25, dt) == pytest.approx(e_race, rel=1e-15)


def test_contact_change_is_detected_on_either_edge() -> None:
    info = np.zeros((2, sk.N_AUX_OUT))
    assert not sk.contact_changed(info, np.zeros(2))
    info[1, sk.AUX_N] = 3.0
    assert sk.contact_changed(info, np.zeros(2))  # closes
    assert not sk.contact_changed(info, np.array([0.0, 1.0]))
    assert sk.contact_changed(np.zeros((2, sk.N_AUX_OUT)), np.array([0.0, 1.0]))  # opens


def _history(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        h = f["transient/history"]
        return {k: h[k][()] for k in ("time", "displacement", "normal_force")}


def test_an_adaptive_run_that_never_grows_is_the_fixed_run(tmp_path: Path) -> None:
    fixed = rd.run(rd.load_deck(TR_DROP), tmp_path / "f" / "tr.h5")
    deck = _deck(tmp_path, 'adaptive = { dt_max = "80 us", calm_steps = 1000000000 }')
    calm = rd.run(rd.load_deck(deck), tmp_path / "a" / "tr.h5")
    a, b = fixed.transient, calm.transient
    assert b.dt_changes == 0 and b.steps == a.steps == 3000
    assert np.array_equal(a.peak_force, b.peak_force)
    assert np.array_equal(a.energy, b.energy)
    ha, hb = _history(tmp_path / "f" / "tr.h5"), _history(tmp_path / "a" / "tr.h5")
    assert np.array_equal(ha["time"], hb["time"]) and np.array_equal(
        ha["displacement"], hb["displacement"]
    )


@pytest.fixture(scope="module")
def adaptive_drop(tmp_path_factory: pytest.TempPathFactory):  # noqa: ANN201
    folder = tmp_path_factory.mktemp("adaptive")
    out = folder / "tr.h5"
    res = rd.run(rd.load_deck(_deck(folder, ADAPTIVE, "output_stride = 8")), out)
    return res.transient, _history(out)


def test_adaptive_steps_grow_and_stay_on_the_grid(adaptive_drop) -> None:  # noqa: ANN001
    r, h = adaptive_drop
    assert r.status == "ok" and r.t_reached == pytest.approx(0.03, abs=1e-15)
    assert r.dt_changes > 2
    assert list(r.step_ratio) == [1, 2, 4, 8]
    assert r.step_ratio_time.sum() == pytest.approx(0.03, rel=1e-12)  # every step accounted
    assert r.step_ratio_time[0] > 0 and r.step_ratio_time[1] > 0  # dt and 2 dt (here)
    assert r.steps < 3000  # fewer steps than the fixed run
    k = h["time"] / 1e-5
    assert np.all(np.abs(k - np.round(k)) < 1e-9)  # on the grid t = k dt (to round-off)
    assert np.all(np.round(k).astype(int) % 8 == 0)  # rows on the stride-8 grid
    assert np.all(np.diff(h["time"]) > 0)


def test_adaptive_drop_agrees_with_the_fixed_step(adaptive_drop, tmp_path: Path) -> None:  # noqa: ANN001
    """Impacts are taken at dt (a contact that closes or opens sends the step back to dt):
    peak forces agree with the fixed step to 1 % (measured 0.2 %), the first contact
    within 3 steps (measured 2: 4.65 vs 4.67 ms, the 2.7 ms fall taken in steps of 2 dt
    at the default tolerance), the motion class is the same."""
    r, _ = adaptive_drop
    deck = _deck(tmp_path, "output_stride = 8")
    f = rd.run(rd.load_deck(deck), tmp_path / "tr.h5").transient
    np.testing.assert_allclose(r.first_contact, f.first_contact, rtol=0, atol=3e-5)
    np.testing.assert_allclose(r.peak_force, f.peak_force, rtol=1e-2)
    assert r.motion == f.motion


def test_adaptive_run_resumed_from_a_checkpoint_is_bit_identical(tmp_path: Path) -> None:
    from tests.test_checkpoint import _interrupt_and_resume, assert_same_results

    deck = _deck(tmp_path, ADAPTIVE, "output_stride = 8", 'checkpoint_every = "5 ms"')
    ref = tmp_path / "ref" / "tr.h5"
    assert rd.run(rd.load_deck(deck), ref).transient.dt_changes > 2
    out = tmp_path / "run" / "tr.h5"
    saved = _interrupt_and_resume(deck, out, 0.015)
    assert saved["ratio"] >= 1
    assert_same_results(ref, out)
