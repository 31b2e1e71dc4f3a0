"""The force-current AMB axes of the drop transient (paper eq. 9-10): parameter table,
bias currents carrying the static load, power events, what the summary reports."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.deck.schema import AMBForceCurrent
from rotordrop_cli.deck.transient import TransientAnalysis
from rotordrop_cli.kernels import amb as ak
from rotordrop_cli.model.dofs import X, Y
from rotordrop_cli.model.rotor import RotorModel


@dataclass(frozen=True)
class NonlinearAMBs:
    """Axes of the force-current AMBs, with what the summary reports about them."""

    axes: ak.AMBAxes
    names: tuple[str, ...]  # "AMB 1 x", ...
    capacity: np.ndarray  # (n_axes,) N
    bias_p: np.ndarray  # (n_axes,) A
    bias_n: np.ndarray
    ks: np.ndarray  # linearized negative stiffness at the operating point, N/m
    ki: np.ndarray  # linearized current gain, N/A


def nonlinear_amb_axes(
    model: RotorModel,
    opt: TransientAnalysis,
    preloads: dict[str, np.ndarray],
    s_dofs: list[int],
    n_z_linear: int,
) -> NonlinearAMBs:
    """Parameter table and power events of every force-current AMB axis.

    Appends the actuator and sensor DOFs to ``s_dofs`` (the Newton unknowns).
    Per-side bias currents carry the static load R of the axis (from the static
    analysis, AMBs holding the rotor centred) at the nominal bias i_b:
    i_bp^2 - i_bn^2 = R g^2 / F_c and i_bp^2 + i_bn^2 = 2 i_b^2 (total bias kept).
    """
    d = model.dofs
    rows, names, cap, bp, bn, ks, ki, events = [], [], [], [], [], [], [], []
    dropped = {a.name for a in model.ambs} if opt.drop.ambs == "all" else set(opt.drop.ambs)

    def index(dof: int) -> int:
        if dof not in s_dofs:
            s_dofs.append(dof)
        return s_dofs.index(dof)

    axis_of: dict[tuple[str, str], int] = {}
    for a in model.ambs:
        ctl = a.controller
        if not isinstance(ctl, AMBForceCurrent):
            continue
        node_b = model.node_of(a.station)
        node_s = model.node_of(a.sensor_station if a.sensor_station is not None else a.station)
        ib = ctl.nominal_bias
        for k, (axis, label) in enumerate(((X, "x"), (Y, "y"))):
            r = float(preloads.get(a.name, np.zeros(2))[k])
            half = r * ctl.gap**2 / (2.0 * ctl.Fc)
            if ib**2 - abs(half) <= 0.0 or ib**2 + abs(half) > ctl.i_limit**2:
                raise AnalysisError(
                    f"AMB '{a.name}' axis {label}: bias current {ib:g} A cannot carry the static "
                    f"load {r:.1f} N within [0, i_limit]; raise bias_current or Fc"
                )
            i_p, i_n = np.sqrt(ib**2 + half), np.sqrt(ib**2 - half)
            row = np.zeros(ak.N_AMB_COLUMNS)
            row[ak.ACT] = index(d.node(node_b, axis))
            row[ak.SENS] = index(d.node(node_s, axis))
            row[ak.Z2] = n_z_linear + 2 * len(rows) + 1
            row[ak.FC], row[ak.GAP], row[ak.IBP], row[ak.IBN] = ctl.Fc, ctl.gap, i_p, i_n
            row[ak.ILIM], row[ak.TAU] = ctl.i_limit, ctl.coil_time_constant
            row[ak.SLEW] = ctl.slew_rate or 0.0
            axis_of[(a.name, label)] = len(rows)
            rows.append(row)
            names.append(f"{a.name} {label}")
            cap.append(ctl.capacity)
            bp.append(i_p)
            bn.append(i_n)
            ks.append(2.0 * ctl.Fc * (i_p**2 + i_n**2) / ctl.gap**3)
            ki.append(2.0 * ctl.Fc * (i_p + i_n) / ctl.gap**2)
            if a.name in dropped:
                events.append((opt.drop.time, axis_of[(a.name, label)], 0.0))
    for ev in opt.amb_events:
        for label in ("x", "y") if ev.axis == "both" else (ev.axis,):
            events.append(
                (ev.time, axis_of[(ev.amb, label)], 1.0 if ev.action == "power_on" else 0.0)
            )
    events.sort(key=lambda e: e[0])
    table = np.array(rows, dtype=float).reshape(-1, ak.N_AMB_COLUMNS)
    return NonlinearAMBs(
        axes=ak.AMBAxes(table, np.array(events, dtype=float).reshape(-1, 3)),
        names=tuple(names),
        capacity=np.array(cap),
        bias_p=np.array(bp),
        bias_n=np.array(bn),
        ks=np.array(ks),
        ki=np.array(ki),
    )
