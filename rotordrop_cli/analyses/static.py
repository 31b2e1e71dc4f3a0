"""Static deflection and support reactions under gravity (paper eq. 11-12).

Statically indeterminate rotors are solved with the support stiffness: the
reactions follow from K q = F with the bearings (and pedestals) elastic. By
default each AMB holds its station centred (pinned x, y), so its reaction
is the preload the AMB bias must supply (paper "Preload", Fig. 2).
"""

from __future__ import annotations

import numpy as np

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.deck.schema import StaticAnalysis
from rotordrop_cli.model.dofs import X, Y
from rotordrop_cli.model.rotor import RotorModel, bearing_matrices
from rotordrop_cli.results.types import StaticResult


def solve_static(model: RotorModel, options: StaticAnalysis | None = None) -> StaticResult:
    """Solve K q = M a_g + F_static with the chosen supports."""
    return static_equilibrium(model, options)[1]


def static_equilibrium(
    model: RotorModel, options: StaticAnalysis | None = None
) -> tuple[np.ndarray, StaticResult]:
    """The full static displacement vector q (n_dof,) and the :class:`StaticResult`."""
    options = options or StaticAnalysis()
    d = model.dofs
    F = model.gravity_force()
    for ld in options.loads:
        node = model.node_of(ld.station)
        F[d.node(node, X)] += ld.fx
        F[d.node(node, Y)] += ld.fy

    K = model.K.copy()
    names: list[str] = []
    kinds: list[str] = []
    stations: list[int] = []
    pinned_groups: list[list[int]] = []
    elastic: list[tuple[int, int]] = []  # (support index, bearing index)
    if options.constrain_stations is not None:
        for st in options.constrain_stations:
            n = model.node_of(st)
            names.append(f"station {st}")
            kinds.append("constraint")
            stations.append(st)
            pinned_groups.append([d.node(n, X), d.node(n, Y)])
    else:
        Kb, _ = bearing_matrices(model, 0.0)
        K += Kb
        for i, b in enumerate(model.bearings):
            names.append(b.name)
            stations.append(b.station)
            if b.rigid:
                kinds.append("rigid")
                pinned_groups.append([d.node(b.node, X), d.node(b.node, Y)])
            else:
                kinds.append("bearing")
                pinned_groups.append([])
                elastic.append((len(names) - 1, i))
        for a in model.ambs:
            n = model.node_of(a.station)
            names.append(a.name)
            kinds.append("amb")
            stations.append(a.station)
            pinned_groups.append([d.node(n, X), d.node(n, Y)])

    pinned = sorted({i for g in pinned_groups for i in g})
    free = np.setdiff1d(np.arange(d.n_dof), pinned)
    Kff = K[np.ix_(free, free)]
    if len(free) and np.linalg.cond(Kff) > 1e14:
        raise AnalysisError(
            "the rotor is not statically supported (singular stiffness): add bearings or AMBs, "
            "or list analyses.static.constrain_stations"
        )
    q = np.zeros(d.n_dof)
    q[free] = np.linalg.solve(Kff, F[free])  # LAPACK gesv: no scipy import at start-up

    reactions = np.zeros((len(names), 2))
    residual = K @ q - F  # = support forces on the rotor at pinned DOFs
    for s, group in enumerate(pinned_groups):
        if group:
            reactions[s] = residual[group]
    for s, i in elastic:
        b = model.bearings[i]
        k, _ = b.coefficients(0.0)
        rel = q[[d.node(b.node, X), d.node(b.node, Y)]]
        if b.pedestal >= 0:
            rel = rel - q[[d.pedestal(b.pedestal, 0), d.pedestal(b.pedestal, 1)]]
        reactions[s] = -k @ rel

    disp = np.stack([q[d.rotor_dofs(k)] for k in range(4)], axis=1)  # (n_nodes, 4)
    st_disp = disp[model.station_node]
    order = np.argsort(model.node_z, kind="stable")
    radial = np.hypot(st_disp[:, 0], st_disp[:, 1])
    node_radial = np.hypot(disp[:, 0], disp[:, 1])
    imax = int(np.argmax(radial))
    return q, StaticResult(
        station_z=np.array(model.station_z),
        displacement=st_disp,
        node_z=np.array(model.node_z)[order],
        node_displacement=disp[order, :2],
        support_names=tuple(names),
        support_kinds=tuple(kinds),
        support_stations=np.array(stations, dtype=int),
        reactions=reactions,
        max_deflection=float(max(radial.max(), node_radial.max())),
        max_deflection_station=imax + 1,
    )
