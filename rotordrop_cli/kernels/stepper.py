"""The step kernels of the drop transient, in one namespace (see README "Transient engine").

* :mod:`~rotordrop_cli.kernels.state`: typed state, accumulators, counters, work buffers and
  output rows (layouts as data), :func:`~rotordrop_cli.kernels.state.record_step`;
* :mod:`~rotordrop_cli.kernels.newmark`: schemes as data, the implicit step and chunk;
* :mod:`~rotordrop_cli.kernels.rk4`: the explicit RK4 chunk;
* :mod:`~rotordrop_cli.kernels.step_control`: adaptive steps (local error, contact changes);
* :mod:`~rotordrop_cli.kernels.energy`: the energy audit of every step;
* :mod:`~rotordrop_cli.kernels.supports`: speed-dependent bearing and AMB coefficients;
* :mod:`~rotordrop_cli.kernels.linalg`: CSR products, banded LU, small dense solve.
"""

from __future__ import annotations

from rotordrop_cli.kernels.auxiliary import (
    aux_forces,
    contact_energy,
    friction_torque,
    race_acceleration,
)
from rotordrop_cli.kernels.energy import (
    EnergyOps,
    energy_step,
    support_energy,
)
from rotordrop_cli.kernels.newmark import (
    DIVERGED,
    DONE,
    DT_EVENT,
    DT_GROW,
    DT_REDUCE,
    NEED_SUBSTEPS,
    NEWTON_FAILED,
    REFACTOR,
    RK4,
    STOPPED,
    Control,
    Implicit,
    Scheme,
    Settings,
    implicit_chunk,
    implicit_step,
    newmark,
    wilson,
)
from rotordrop_cli.kernels.rk4 import (
    Explicit,
    explicit_chunk,
)
from rotordrop_cli.kernels.state import (
    ACC_LAYOUT,
    AUX_CONTACT,
    AUX_DELTA,
    AUX_FX,
    AUX_FY,
    AUX_N,
    AUX_RACE,
    AUX_T,
    AUX_VT,
    N_AUX_OUT,
    STATE_LAYOUT,
    Accumulators,
    Counters,
    Output,
    State,
    Work,
    carry_state,
    copy_into,
    dims,
    new_accumulators,
    new_counters,
    new_state,
    new_work,
    record_step,
    scalars,
    store_row,
)
from rotordrop_cli.kernels.step_control import contact_changed, local_error

#: the work terms of the energy audit (accumulator fields), see kernels/energy.py
ENERGY_TERMS = tuple(name for name, _ in ACC_LAYOUT if name.startswith("w_") and name != "w_prev")

# names of the scalar state fields (``scalars(st)[T_]``)
T_, PHI, OMEGA, OMEGA_DOT, TORQUE = "t", "phi", "omega", "omega_dot", "torque"

__all__ = [
    "ACC_LAYOUT",
    "AUX_CONTACT",
    "AUX_DELTA",
    "AUX_FX",
    "AUX_FY",
    "AUX_N",
    "AUX_RACE",
    "AUX_T",
    "AUX_VT",
    "Accumulators",
    "Control",
    "Counters",
    "DIVERGED",
    "DONE",
    "DT_EVENT",
    "DT_GROW",
    "DT_REDUCE",
    "ENERGY_TERMS",
    "EnergyOps",
    "Explicit",
    "Implicit",
    "NEED_SUBSTEPS",
    "NEWTON_FAILED",
    "N_AUX_OUT",
    "OMEGA",
    "OMEGA_DOT",
    "Output",
    "PHI",
    "REFACTOR",
    "RK4",
    "STATE_LAYOUT",
    "STOPPED",
    "Scheme",
    "Settings",
    "State",
    "TORQUE",
    "T_",
    "Work",
    "aux_forces",
    "carry_state",
    "contact_energy",
    "copy_into",
    "dims",
    "energy_step",
    "explicit_chunk",
    "friction_torque",
    "implicit_chunk",
    "implicit_step",
    "local_error",
    "contact_changed",
    "new_accumulators",
    "new_counters",
    "new_state",
    "new_work",
    "newmark",
    "race_acceleration",
    "record_step",
    "scalars",
    "store_row",
    "support_energy",
    "wilson",
]
