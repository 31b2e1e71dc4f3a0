"""The energy audit of a finished run (analyses/transient/outcome.py)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from rotordrop_cli.analyses.transient import outcome
from rotordrop_cli.kernels import stepper as sk


def _run(m: float, g: float) -> SimpleNamespace:
    """A point mass under gravity: one DOF, F_g = -m g (y up)."""
    model = SimpleNamespace(M=np.array([[m]]), K=np.zeros((1, 1)), pinned=np.zeros(0, dtype=int))
    acc = SimpleNamespace(**{name: np.zeros(1) for name in sk.ENERGY_TERMS})
    return SimpleNamespace(model=model, acc=acc, loads=SimpleNamespace(base=np.array([-m * g])))


def _state(q: float, v: float) -> SimpleNamespace:
    z = np.zeros(1)
    return SimpleNamespace(q=np.array([q]), v=np.array([v]), e_bearings=z, e_amb=z, e_contact=z)


def test_free_fall_conserves_energy_and_its_residual_is_relative_to_the_kinetic_energy() -> None:
    """E = 1/2 m v^2 - F_g q stays 0 in a free fall from rest (v = -g t, q = -g t^2 / 2);
    a round-off residual is small against the kinetic energy the fall gained (it read 1.0
    when only |E(0)| + |E(t)| ~ 0 scaled it)."""
    m, g, t = 2.0, 9.81, 4.5e-3
    run = _run(m, g)
    e0 = outcome.energy_of(run, _state(0.0, 0.0))
    end = _state(-0.5 * g * t * t * (1 + 1e-12), -g * t)  # a round-off-sized error
    e1 = outcome.energy_of(run, end)
    assert e0 == 0.0 and 0 < abs(e1) < 1e-14
    audit = outcome.energy_audit(run, end, e0)
    kinetic = 0.5 * m * (g * t) ** 2
    assert audit["residual"] == pytest.approx(e1, abs=0)
    assert abs(audit["residual_rel"]) < 1e-11
    assert audit["residual_rel"] == pytest.approx(e1 / (abs(e1) + kinetic))


def test_created_energy_is_the_residual() -> None:
    """A state with 1 J more than the work done on it: residual 1 J."""
    run = _run(1.0, 0.0)
    end = _state(0.0, np.sqrt(2.0))  # 1 J of kinetic energy from nothing
    audit = outcome.energy_audit(run, end, 0.0)
    assert audit["residual"] == pytest.approx(1.0)
    assert audit["residual_rel"] == pytest.approx(0.5)  # 1 / (|E(t)| + kinetic)
