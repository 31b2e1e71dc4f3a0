"""Step size control of the adaptive implicit path (deck ``adaptive``; README "Adaptive
time stepping"): the local error estimate of a step and the contact-change test that sends
a step back to dt. Used by :func:`rotordrop_cli.kernels.newmark.implicit_chunk`."""

from __future__ import annotations

from typing import Any

import numpy as np

from rotordrop_cli.kernels.contact import RACE_J, RACE_R
from rotordrop_cli.kernels.jit import kernel
from rotordrop_cli.kernels.state import AUX_N

CALM = 1.0 / 16.0  # a step counts as calm below this fraction of the error tolerance


@kernel
def contact_changed(info: np.ndarray, touching: np.ndarray) -> bool:
    """Whether a contact closed or opened in the step (normal force vs the last step's)."""
    for b in range(touching.shape[0]):
        if (info[b, AUX_N] > 0.0) != (touching[b] > 0.0):
            return True
    return False


@kernel
def local_error(
    st: Any, bk: Any, s_dofs: np.ndarray, aux: np.ndarray, beta: float, dt: float
) -> float:
    """Local error estimate of a step at the journals, in m: the Newmark displacement
    error |beta - 1/6| dt^2 max |a_n+1 - a_n| at the contact and AMB DOFs (Zienkiewicz &
    Xie 1991) and, for rotating races (backward Euler, first order), the slip distance the
    race-speed error makes in the step, R_r dt^2 / 2 |w'_n+1 - w'_n|."""
    da = 0.0
    for i in range(s_dofs.shape[0]):
        j = s_dofs[i]
        da = max(da, abs(st.a[j] - bk.a[j]))
    err = abs(beta - 1.0 / 6.0) * dt * dt * da
    for b in range(aux.shape[0]):
        if aux[b, RACE_J] > 0.0:
            e_r = 0.5 * dt * dt * aux[b, RACE_R] * abs(st.race_a[b] - bk.race_a[b])
            err = max(err, e_r)
    return err
