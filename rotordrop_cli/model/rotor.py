"""The compiled rotor model: immutable matrices and the parts attached to them.

:func:`compile_model` turns a :class:`~rotordrop_cli.deck.Deck` into a
:class:`RotorModel`. Matrices are assembled once; speed dependence is handled
by small functions (:func:`bearing_matrices`, :func:`stiffness`,
:func:`damping`), never by mutating the model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rotordrop_cli.deck.amb import AMBStiffness
from rotordrop_cli.deck.schema import AMB, AuxBearing, Deck
from rotordrop_cli.model.dofs import TX, TY, DofMap, X, Y
from rotordrop_cli.model.elements import (
    disk_matrices,
    segment_mass_properties,
    shaft_element,
    tapered_shaft_element,
)

_COEFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class LinearBearing:
    """A linear bearing between a rotor node and ground or a pedestal.

    ``table`` has shape (n_speeds, 8): kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy
    at ``speeds`` [rad/s] (a single row when constant).
    """

    name: str
    station: int
    node: int
    rigid: bool
    speeds: np.ndarray
    table: np.ndarray
    pedestal: int = -1  # index into RotorModel.pedestals, -1 = ground

    def coefficients(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """(K, C), each (2, 2), at spin speed ``omega`` [rad/s]."""
        if len(self.speeds) == 1:
            row = self.table[0]
        else:
            row = np.array([np.interp(omega, self.speeds, self.table[:, j]) for j in range(8)])
        return row[:4].reshape(2, 2), row[4:].reshape(2, 2)


@dataclass(frozen=True)
class Pedestal:
    """Support mass (x, y) to ground under a bearing."""

    bearing: str
    mass: float
    k: tuple[float, float]
    c: tuple[float, float]


@dataclass(frozen=True)
class Element:
    """One finite element of a shaft, geometry kept for drawings and reports.

    ``od``/``id``/``mass_od``/``mass_id`` are the mean diameters of a tapered
    element; ``od_ends``/``id_ends`` give its (left, right) stiffness section.
    """

    shaft: int
    node_a: int
    node_b: int
    length: float
    od: float
    id: float
    mass_od: float
    mass_id: float
    mass: float
    od_ends: tuple[float, float] | None = None
    id_ends: tuple[float, float] | None = None


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body mass properties of the whole rotor (shafts + disks)."""

    mass: float  # kg
    length: float  # m, overall axial extent
    cg: float  # m, axial position of the centre of gravity
    polar: float  # kg m^2, about the spin axis
    transverse: float  # kg m^2, about a diametral axis through the CG


@dataclass(frozen=True)
class RotorModel:
    """Immutable finite-element rotor model (SI units).

    Matrices are (n_dof, n_dof) over the layout of :attr:`dofs`:
    ``M`` mass, ``K`` structural stiffness (shafts, flexible couplings,
    pedestal supports; no bearings), ``G`` gyroscopic (multiply by spin speed),
    ``P`` polar rotary inertia (synchronous-whirl critical speeds),
    ``C`` structural damping (pedestal dampers, coupling dampers).
    """

    title: str
    dofs: DofMap
    node_z: np.ndarray
    station_z: np.ndarray
    station_node: np.ndarray
    station_shaft: np.ndarray
    elements: tuple[Element, ...]
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    P: np.ndarray
    bearings: tuple[LinearBearing, ...]
    pedestals: tuple[Pedestal, ...]
    ambs: tuple[AMB, ...]
    aux_bearings: tuple[AuxBearing, ...]
    unbalance: np.ndarray  # (n_imbalance, 3): node, m*e [kg m], angle [rad]
    gravity: np.ndarray  # (2,) gx, gy [m/s^2]
    pinned: np.ndarray  # DOFs pinned by rigid bearings
    mass_properties: MassProperties
    n_bodies: int  # rotor bodies not joined by couplings (rigid-body mode count / 2 per plane)
    disk_nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def n_dof(self) -> int:
        return self.dofs.n_dof

    @property
    def n_stations(self) -> int:
        return len(self.station_z)

    def node_of(self, station: int) -> int:
        """Node index of a 1-based deck station."""
        return int(self.station_node[station - 1])

    def _uniform(self, ax: float, ay: float) -> np.ndarray:
        a = np.zeros(self.n_dof)
        a[self.dofs.rotor_dofs(X)] = ax
        a[self.dofs.rotor_dofs(Y)] = ay
        for i in range(len(self.pedestals)):
            a[self.dofs.pedestal(i, 0)] = ax
            a[self.dofs.pedestal(i, 1)] = ay
        return self.M @ a

    def translation_force(self, direction: int) -> np.ndarray:
        """M e: the inertial load of a unit acceleration of the whole rotor and its
        pedestals in ``direction`` (X or Y), shape (n_dof,)."""
        return self._uniform(1.0, 0.0) if direction == X else self._uniform(0.0, 1.0)

    def gravity_force(self) -> np.ndarray:
        """Consistent gravity load F_g = M a_g (paper eq. 11-12), shape (n_dof,)."""
        return self._uniform(float(self.gravity[0]), float(self.gravity[1]))

    def station_recovery(self) -> np.ndarray:
        """(2 n_stations, n_dof): row 2 j + c gives the x (c = 0) or y (c = 1)
        displacement of station j + 1 from the DOF vector."""
        R = np.zeros((2 * self.n_stations, self.n_dof))
        for j, node in enumerate(self.station_node):
            R[2 * j, self.dofs.node(int(node), X)] = 1.0
            R[2 * j + 1, self.dofs.node(int(node), Y)] = 1.0
        return R


def bearing_matrices(model: RotorModel, omega: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Global (K_b, C_b) of the linear bearings at spin speed ``omega``."""
    n = model.n_dof
    Kb, Cb = np.zeros((n, n)), np.zeros((n, n))
    for b in model.bearings:
        if b.rigid:
            continue
        k, c = b.coefficients(omega)
        rotor = [model.dofs.node(b.node, X), model.dofs.node(b.node, Y)]
        ends = [(rotor, 1.0)]
        if b.pedestal >= 0:
            ends.append(
                ([model.dofs.pedestal(b.pedestal, 0), model.dofs.pedestal(b.pedestal, 1)], -1.0)
            )
        for ri, si in ends:
            for rj, sj in ends:
                Kb[np.ix_(ri, rj)] += si * sj * k
                Cb[np.ix_(ri, rj)] += si * sj * c
    return Kb, Cb


def speed_dependent(model: RotorModel) -> bool:
    """True when a bearing or stiffness-model AMB has coefficients tabulated over speed."""
    if any(len(b.speeds) > 1 for b in model.bearings):
        return True
    return any(
        isinstance(a.controller, AMBStiffness) and a.controller.speeds is not None
        for a in model.ambs
    )


def stiffness(model: RotorModel, omega: float = 0.0) -> np.ndarray:
    """Total linear stiffness K + K_bearings(omega)."""
    return model.K + bearing_matrices(model, omega)[0]


def damping(model: RotorModel, omega: float = 0.0) -> np.ndarray:
    """Total linear damping C + C_bearings(omega) (gyroscopics separate: omega * G)."""
    return model.C + bearing_matrices(model, omega)[1]


def compile_model(deck: Deck, refine: int = 1) -> RotorModel:
    """Compile a deck into a :class:`RotorModel`.

    ``refine`` splits every deck element into that many equal finite
    elements (mesh-convergence studies); deck stations stay nodes.
    """
    if refine < 1:
        raise ValueError("refine must be >= 1")
    mats = {m.name: m for m in deck.materials}
    rigid_pairs = {
        max(c.station_a, c.station_b): min(c.station_a, c.station_b)
        for c in deck.couplings
        if c.kind == "rigid"
    }

    # --- nodes: stations of each shaft (rigid couplings merge two stations into
    # one node), then interior nodes of refined elements
    station_node: list[int] = []
    station_z: list[float] = []
    station_shaft: list[int] = []
    node_z: list[float] = []
    elements: list[Element] = []
    resolved: list[tuple] = []
    for s_idx, shaft in enumerate(deck.shafts):
        first = len(station_node)
        z = shaft.z0
        for k in range(len(shaft.elements) + 1):
            st = first + k + 1
            if st in rigid_pairs:
                node = station_node[rigid_pairs[st] - 1]
            else:
                node = len(node_z)
                node_z.append(z)
            station_node.append(node)
            station_z.append(z)
            station_shaft.append(s_idx)
            if k < len(shaft.elements):
                z += shaft.elements[k].length
        for e, el in enumerate(shaft.elements):
            mat = mats[el.material]
            mmat = mats[el.mass_material] if el.mass_material else mat
            za = station_z[first + e]
            chain = [station_node[first + e]]
            for k in range(1, refine):
                chain.append(len(node_z))
                node_z.append(za + k * el.length / refine)
            chain.append(station_node[first + e + 1])
            d = el.diameters
            dm = el.mass_diameters
            for k in range(refine):
                x0, x1 = k / refine, (k + 1) / refine
                sub = tuple(
                    (q[0] + (q[1] - q[0]) * x0, q[0] + (q[1] - q[0]) * x1)
                    for q in ((d[0], d[1]), (d[2], d[3]), (dm[0], dm[1]), (dm[2], dm[3]))
                )
                resolved.append(
                    (s_idx, chain[k], chain[k + 1], el.length / refine, el, mat, mmat, sub)
                )

    n_nodes = len(node_z)
    ped_bearings = [b for b in deck.bearings if b.pedestal is not None]
    dofs = DofMap(n_nodes, len(ped_bearings))
    n = dofs.n_dof
    M, K, C, G, P = (np.zeros((n, n)) for _ in range(5))

    for s, a, b, L, el, mat, mmat, (od, id_, mod_, mid_) in resolved:
        args = (L, mat.E, mat.shear_modulus, mat.poisson)
        if el.is_tapered:
            ke, me, ge, pe = tapered_shaft_element(*args, od, id_, mmat.density, mod_, mid_)
        else:
            ke, me, ge, pe = shaft_element(*args, od[0], id_[0], mmat.density, mod_[0], mid_[0])
        idx = np.concatenate([dofs.node_dofs(a), dofs.node_dofs(b)])
        ix = np.ix_(idx, idx)
        K[ix] += ke
        C[ix] += mat.damping_beta * ke  # material damping (stiffness proportional)
        M[ix] += me
        G[ix] += ge
        P[ix] += pe
        mass = segment_mass_properties(L, mmat.density, mod_, mid_)[0]
        mean = [0.5 * (q[0] + q[1]) for q in (od, id_, mod_, mid_)]
        ends = (od, id_) if el.is_tapered else (None, None)
        elements.append(Element(s, a, b, L, *mean, mass, *ends))

    disk_nodes = []
    for d in deck.disks:
        node = station_node[d.station - 1]
        md, gd, pd = disk_matrices(d.mass, d.Ip, d.It)
        ix = np.ix_(dofs.node_dofs(node), dofs.node_dofs(node))
        M[ix] += md
        G[ix] += gd
        P[ix] += pd
        disk_nodes.append(node)

    # flexible couplings: lateral and angular springs between two nodes
    for c in deck.couplings:
        if c.kind != "flexible":
            continue
        na, nb = station_node[c.station_a - 1], station_node[c.station_b - 1]
        for direction, k, cc in (
            (X, c.k_lateral, c.c_lateral),
            (Y, c.k_lateral, c.c_lateral),
            (TX, c.k_angular, c.c_angular),
            (TY, c.k_angular, c.c_angular),
        ):
            ia, ib = dofs.node(na, direction), dofs.node(nb, direction)
            for mat_, val in ((K, k), (C, cc)):
                mat_[ia, ia] += val
                mat_[ib, ib] += val
                mat_[ia, ib] -= val
                mat_[ib, ia] -= val

    bearings: list[LinearBearing] = []
    pedestals: list[Pedestal] = []
    pinned: list[int] = []
    for b in deck.bearings:
        node = station_node[b.station - 1]
        speeds = np.array(b.speeds if b.speeds is not None else [0.0])
        table = np.zeros((len(speeds), 8))
        for j, key in enumerate(_COEFS):
            v = getattr(b, key)
            table[:, j] = v if isinstance(v, list) else float(v)
        ped = -1
        if b.pedestal is not None:
            ped = len(pedestals)
            p = b.pedestal
            pedestals.append(Pedestal(b.name, p.mass, (p.kxx, p.kyy), (p.cxx, p.cyy)))
            for d_, k, cc in ((0, p.kxx, p.cxx), (1, p.kyy, p.cyy)):
                i = dofs.pedestal(ped, d_)
                M[i, i] += p.mass
                K[i, i] += k
                C[i, i] += cc
        if b.rigid:
            pinned += [dofs.node(node, X), dofs.node(node, Y)]
        bearings.append(
            LinearBearing(b.name, b.station, node, b.rigid, _frozen(speeds), _frozen(table), ped)
        )

    unb = np.array(
        [[station_node[u.station - 1], u.amount, u.angle] for u in deck.imbalances]
    ).reshape(-1, 3)

    # bodies: shafts joined by couplings count as one
    parent = list(range(len(deck.shafts)))

    def find(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for c in deck.couplings:
        ra, rb = find(station_shaft[c.station_a - 1]), find(station_shaft[c.station_b - 1])
        parent[ra] = rb
    n_bodies = len({find(i) for i in range(len(deck.shafts))})

    return RotorModel(
        title=deck.meta.title,
        dofs=dofs,
        node_z=_frozen(np.array(node_z)),
        station_z=_frozen(np.array(station_z)),
        station_node=_frozen(np.array(station_node)),
        station_shaft=_frozen(np.array(station_shaft)),
        elements=tuple(elements),
        M=_frozen(M),
        K=_frozen(K),
        C=_frozen(C),
        G=_frozen(G),
        P=_frozen(P),
        bearings=tuple(bearings),
        pedestals=tuple(pedestals),
        ambs=tuple(deck.ambs),
        aux_bearings=tuple(deck.aux_bearings),
        unbalance=_frozen(unb),
        gravity=_frozen(np.array(deck.environment.gravity, dtype=float)),
        pinned=_frozen(np.array(sorted(pinned), dtype=int)),
        mass_properties=mass_properties(deck),
        n_bodies=n_bodies,
        disk_nodes=_frozen(np.array(disk_nodes, dtype=int)),
    )


def mass_properties(deck: Deck) -> MassProperties:
    """Exact rigid-body mass properties from the deck geometry (cylinders + disks)."""
    mats = {m.name: m for m in deck.materials}
    parts: list[tuple[float, float, float, float]] = []  # mass, z, polar, own transverse
    zmin, zmax = np.inf, -np.inf
    for shaft in deck.shafts:
        z = shaft.z0
        zmin = min(zmin, z)
        for el in shaft.elements:
            rho = mats[el.mass_material or el.material].density
            d = el.mass_diameters
            m, zc, polar, trans = segment_mass_properties(
                el.length, rho, (d[0], d[1]), (d[2], d[3])
            )
            parts.append((m, z + zc, polar, trans))
            z += el.length
        zmax = max(zmax, z)
    zs = {}
    for shaft, rng in zip(deck.shafts, deck.shaft_stations(), strict=True):
        z = shaft.z0
        for k, st in enumerate(rng):
            zs[st] = z
            if k < len(shaft.elements):
                z += shaft.elements[k].length
    for d in deck.disks:
        parts.append((d.mass, zs[d.station], d.Ip, d.It))
    arr = np.array(parts)
    mass = arr[:, 0].sum()
    cg = (arr[:, 0] * arr[:, 1]).sum() / mass
    transverse = (arr[:, 3] + arr[:, 0] * (arr[:, 1] - cg) ** 2).sum()
    return MassProperties(
        float(mass), float(zmax - zmin), float(cg), float(arr[:, 2].sum()), float(transverse)
    )
