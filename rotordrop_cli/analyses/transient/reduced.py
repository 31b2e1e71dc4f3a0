"""The transient on a Craig-Bampton reduced model: build it from the deck's
``[analyses.transient] reduction`` and check it against the full model.

The check of every reduced run: the undamped natural frequencies of the rotor on the
auxiliary bearings (their first contact layer as a spring, linear bearings at rest, AMBs
off: the system the time step is checked on, :func:`.drop_setup.periods`) of the reduced
and of the full model, for every full-model mode below cutoff / 3; the largest relative
difference is stored with the result. Craig-Bampton frequencies converge from above as
modes are added, so the difference is the reduction's error on them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.deck.schema import AMBForceCurrent
from rotordrop_cli.deck.transient import TransientAnalysis
from rotordrop_cli.kernels import contact as ck
from rotordrop_cli.model.dofs import X, Y
from rotordrop_cli.model.reduction import (
    ReducedModel,
    ReductionError,
    craig_bampton,
    lowest_modes,
)
from rotordrop_cli.model.rotor import RotorModel, bearing_matrices

WARN_ERROR = 0.01  # a frequency error above 1 % below cutoff / 3 is a warning of the run


@dataclass(frozen=True)
class ReductionCheck:
    """Natural frequencies below cutoff / 3: full model, reduced model, largest error."""

    full_hz: np.ndarray
    reduced_hz: np.ndarray
    max_error: float  # relative (NaN: no mode below cutoff / 3)

    def warning(self, cutoff: float) -> str | None:
        if self.max_error > WARN_ERROR:
            return (
                f"reduced model: natural frequencies below {cutoff / 3:g} Hz off by up to "
                f"{100 * self.max_error:.2g} % from the full model; raise reduction.cutoff"
            )
        return None


def _on_contacts(model: RotorModel, aux: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, M) of the rotor on the first contact layer of each aux bearing, pinned DOFs
    removed."""
    K = model.K + bearing_matrices(model, 0.0)[0]
    d = model.dofs
    for b, a in enumerate(model.aux_bearings):
        n = model.node_of(a.station)
        for c in (X, Y):
            K[d.node(n, c), d.node(n, c)] += aux[b, ck.K0]
    free = np.setdiff1d(np.arange(model.n_dof), model.pinned)
    return K[np.ix_(free, free)], model.M[np.ix_(free, free)]


def _frequencies(K: np.ndarray, M: np.ndarray, f_max: float = np.inf) -> np.ndarray:
    """Undamped natural frequencies [Hz] up to ``f_max``."""
    K, M = 0.5 * (K + K.T), 0.5 * (M + M.T)
    if not np.isfinite(f_max):
        lam = sla.eigh(K, M, eigvals_only=True)
    else:
        lam = lowest_modes(K, M, f_max, vectors=False)[0]
    return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)


def check(reduced: ReducedModel, aux: np.ndarray) -> ReductionCheck:
    """Frequencies of the reduced and full model on the aux bearings below cutoff / 3."""
    assert reduced.full is not None
    f_full = _frequencies(*_on_contacts(reduced.full, aux), reduced.cutoff / 3.0)
    f_red = _frequencies(*_on_contacts(reduced, aux))
    below = f_full[f_full <= reduced.cutoff / 3.0]
    k = min(len(below), len(f_red))
    if k == 0:
        return ReductionCheck(below, f_red[:0], float("nan"))
    ref = np.maximum(below[:k], 1e-6)
    err = float(np.max(np.abs(f_red[:k] - below[:k]) / ref))
    if len(below) > len(f_red):
        err = float("inf")
    return ReductionCheck(below, f_red[:k], err)


def idle_ambs(model: RotorModel, opt: TransientAnalysis) -> frozenset[str]:
    """Linear AMBs never powered in the run (dropped at t = 0): no force acts at their
    stations, which need not be retained. Force-current AMBs are Newton unknowns (and may
    be powered on by an event): always retained."""
    if opt.drop.time > 0.0 or opt.drop.decay_time > 0.0:  # powered, or a decaying preload
        return frozenset()
    dropped = {a.name for a in model.ambs} if opt.drop.ambs == "all" else set(opt.drop.ambs)
    return frozenset(
        a.name
        for a in model.ambs
        if a.name in dropped and not isinstance(a.controller, AMBForceCurrent)
    )


def reduce_for(
    model: RotorModel, opt: TransientAnalysis, aux: np.ndarray
) -> tuple[ReducedModel, ReductionCheck]:
    """The reduced model of the deck's ``reduction`` and its check."""
    red = opt.reduction
    assert red is not None
    stations = [b.station for b in opt.blade_loss] + [ld.station for ld in opt.loads]
    try:
        reduced = craig_bampton(model, stations, red.cutoff, red.max_modes, idle_ambs(model, opt))
    except ReductionError as e:
        raise AnalysisError(f"analyses.transient.reduction: {e}") from None
    return reduced, check(reduced, aux)
