"""Craig-Bampton reduction of a rotor model for the drop transient.

The physical DOFs every nonlinear or speed-dependent force acts on are kept as they are
(the *boundary*: x and y of the auxiliary-bearing, AMB actuator and sensor, linear bearing,
imbalance, blade-loss and load stations, and every pedestal DOF); the rest of the rotor
(the *interior*) is described by

    q_i = Psi q_b + Phi eta + R xi,

Psi = -K_ii^-1 K_ib the static constraint modes, Phi the fixed-interface modes of
(K_ii, M_ii) below a cut-off frequency (mass-normalised), R the fixed-interface static
deflections under a unit translation acceleration in x and y (residual vectors: the static
sag under gravity, shock or any uniform acceleration is represented exactly). With
q = T r, r = (q_b, eta, xi), the reduced matrices are T^T A T for A in M, K, C, G, P
(Craig and Bampton, AIAA J. 6, 1968; gyroscopic matrix projected on the same basis, as in
the rotordynamics reductions of Wagner et al. and ROSS). Rows of T at the boundary are the
identity, so a bearing, AMB or contact force at a boundary DOF is applied exactly; pinned
DOFs (rigid bearings) have zero rows.

:class:`ReducedModel` is a :class:`~rotordrop_cli.model.rotor.RotorModel` over the reduced
coordinates: its :class:`ReducedDofMap` maps a boundary DOF to its reduced index, so the
transient's set-up (bearing, AMB and contact matrices built from the DOF map) runs on it
unchanged. The static and modal analyses, dt adequacy and plots keep the full model.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
import scipy.linalg as sla

from rotordrop_cli.model.dofs import TX, TY, DofMap, X, Y
from rotordrop_cli.model.rotor import RotorModel


class ReductionError(ValueError):
    """The retained DOFs do not constrain the interior (a located deck error upstream)."""


@dataclass(frozen=True)
class ReducedDofMap(DofMap):
    """Reduced index of each retained physical DOF (-1: interior or pinned)."""

    position: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64), compare=False)
    n_reduced: int = 0

    @property
    def n_dof(self) -> int:
        return self.n_reduced

    def _at(self, full: int) -> int:
        p = int(self.position[full])
        if p < 0:
            raise ReductionError(f"DOF {full} of the full model is not a retained DOF")
        return p

    def node(self, node: int, direction: int = X) -> int:
        return self._at(4 * node + direction)

    def pedestal(self, index: int, direction: int = X) -> int:
        return self._at(4 * self.n_nodes + 2 * index + direction)

    def node_dofs(self, node: int) -> np.ndarray:
        raise ReductionError("node_dofs: a reduced model keeps only x and y of retained nodes")

    def rotor_dofs(self, direction: int) -> np.ndarray:
        raise ReductionError("rotor_dofs: use RotorModel.translation_force on a reduced model")

    def plane_xz(self) -> np.ndarray:
        raise ReductionError("plane_xz: not defined on a reduced model")


@dataclass(frozen=True)
class ReducedModel(RotorModel):
    """A rotor model in Craig-Bampton coordinates r (q = T r); ``full`` is the model it
    reduces."""

    full: RotorModel | None = None
    T: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), compare=False)
    n_boundary: int = 0
    n_modes: int = 0  # fixed-interface modes kept
    n_residual: int = 0  # static residual vectors (uniform accelerations)
    cutoff: float = 0.0  # Hz
    mode_frequencies: np.ndarray = field(default_factory=lambda: np.zeros(0), compare=False)

    def translation_force(self, direction: int) -> np.ndarray:
        assert self.full is not None
        return self.T.T @ self.full.translation_force(direction)

    def gravity_force(self) -> np.ndarray:
        assert self.full is not None
        return self.T.T @ self.full.gravity_force()

    def station_recovery(self) -> np.ndarray:
        assert self.full is not None
        return self.full.station_recovery() @ self.T

    def reduce_state(self, q: np.ndarray) -> np.ndarray:
        """Reduced coordinates of a full-model state: the mass-weighted least-squares fit
        (exact for a state in the span of T, e.g. a static equilibrium)."""
        assert self.full is not None
        return np.linalg.solve(self.M, self.T.T @ (self.full.M @ q))

    def expand(self, r: np.ndarray) -> np.ndarray:
        return self.T @ r


def boundary_nodes(
    model: RotorModel, stations: list[int], idle_ambs: frozenset[str] = frozenset()
) -> list[int]:
    """Nodes whose x and y are retained: aux bearings, AMB actuators and sensors (but those
    of ``idle_ambs``, never powered in the run), linear bearings, imbalances and the given
    deck ``stations`` (blade loss, load steps)."""
    nodes = {model.node_of(a.station) for a in model.aux_bearings}
    for a in model.ambs:
        if a.name in idle_ambs:
            continue
        nodes.add(model.node_of(a.station))
        if a.sensor_station is not None:
            nodes.add(model.node_of(a.sensor_station))
    nodes |= {int(b.node) for b in model.bearings}
    nodes |= {int(n) for n in model.unbalance[:, 0]} if len(model.unbalance) else set()
    nodes |= {model.node_of(s) for s in stations}
    return sorted(nodes)


def _boundary_dofs(model: RotorModel, nodes: list[int], rotations: bool) -> np.ndarray:
    d = model.dofs
    dirs = (X, Y, TX, TY) if rotations else (X, Y)
    b = [d.node(n, c) for n in nodes for c in dirs]
    b += [d.pedestal(i, c) for i in range(len(model.pedestals)) for c in (0, 1)]
    pinned = set(int(i) for i in model.pinned)
    return np.array([i for i in b if i not in pinned], dtype=np.int64)


DENSE_EIGEN = 300  # DOFs up to which the modes come from the dense solver


def lowest_modes(
    K: np.ndarray, M: np.ndarray, f_max: float, vectors: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs (w^2, mass-normalised shapes) of K x = w^2 M x with w <= 2 pi f_max,
    ascending: the dense symmetric solver for small matrices, sparse shift-invert Lanczos
    (ARPACK about a small negative shift, more vectors until one is above f_max) above
    :data:`DENSE_EIGEN` DOFs."""
    top = (2.0 * np.pi * f_max) ** 2
    n = K.shape[0]
    if n <= DENSE_EIGEN:
        if vectors:
            return sla.eigh(K, M, subset_by_value=(-np.inf, top))
        return sla.eigh(K, M, eigvals_only=True, subset_by_value=(-np.inf, top)), np.zeros(0)
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    Ks, Ms = sp.csc_matrix(K), sp.csc_matrix(M)
    k = min(16, n - 2)
    while True:
        lam, phi = spla.eigsh(Ks, k, Ms, sigma=-1.0, which="LM", tol=1e-14)
        order = np.argsort(lam)
        lam, phi = lam[order], phi[:, order]
        if lam[-1] > top or k >= n - 2:
            keep = lam <= top
            # ARPACK's shapes are M-orthonormal up to its tolerance: normalise exactly
            phi = phi[:, keep]
            phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))
            return lam[keep], phi
        k = min(2 * k, n - 2)


def _interior_factor(K: np.ndarray, i: np.ndarray) -> tuple | None:
    Kii = K[np.ix_(i, i)]
    try:
        c = sla.cho_factor(Kii)
    except sla.LinAlgError:
        return None
    # Cholesky of a numerically singular K_ii may still succeed: check the pivots
    d = np.abs(np.diag(c[0]))
    return c if d.min() > 1e-7 * d.max() else None


def craig_bampton(
    model: RotorModel,
    stations: list[int],
    cutoff: float,
    max_modes: int = 400,
    idle_ambs: frozenset[str] = frozenset(),
) -> ReducedModel:
    """Reduce ``model`` keeping the boundary of :func:`boundary_nodes` and the
    fixed-interface modes below ``cutoff`` Hz (at most ``max_modes``). When x and y alone
    leave a rotor body free to tilt (one retained node on it), the rotations of the retained
    nodes are kept too."""
    n = model.n_dof
    nodes = boundary_nodes(model, stations, idle_ambs)
    pinned = np.asarray(model.pinned, dtype=np.int64)
    for rotations in (False, True):
        b = _boundary_dofs(model, nodes, rotations)
        i = np.setdiff1d(np.setdiff1d(np.arange(n), b), pinned)
        fac = _interior_factor(model.K, i) if len(i) else ()
        if fac is not None:
            break
    else:
        raise ReductionError(
            "reduction: the retained stations do not hold the rest of the rotor (a body with "
            "no retained station); add a bearing or use the full model"
        )
    Kib = model.K[np.ix_(i, b)]
    Mii, Kii = model.M[np.ix_(i, i)], model.K[np.ix_(i, i)]
    psi = -sla.cho_solve(fac, Kib) if len(i) else np.zeros((0, len(b)))
    if len(i):
        lam, phi = lowest_modes(Kii, Mii, cutoff)
        f = np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)
        keep = np.flatnonzero(f <= cutoff)[:max_modes]
        phi, f = phi[:, keep], f[keep]
        # residual vectors: static deflection of the interior under a unit acceleration
        res: list[np.ndarray] = []
        for direction in (X, Y):
            r = sla.cho_solve(fac, model.translation_force(direction)[i])
            size = float(np.sqrt(max(r @ (Mii @ r), 0.0)))
            r = r - phi @ (phi.T @ (Mii @ r))  # M-orthogonal to the kept modes
            for prev in res:
                r = r - prev * (prev @ (Mii @ r))
            norm = float(np.sqrt(max(r @ (Mii @ r), 0.0)))
            if norm > 1e-9 * size:  # not already in the span (no gravity: nothing to add)
                res.append(r / norm)
        R = np.column_stack(res) if res else np.zeros((len(i), 0))
    else:
        phi, f, R = np.zeros((0, 0)), np.zeros(0), np.zeros((0, 0))
    nb, nm, nr = len(b), phi.shape[1], R.shape[1]
    T = np.zeros((n, nb + nm + nr))
    T[b, np.arange(nb)] = 1.0
    if len(i):
        T[np.ix_(i, np.arange(nb))] = psi
        T[np.ix_(i, nb + np.arange(nm))] = phi
        T[np.ix_(i, nb + nm + np.arange(nr))] = R
    position = np.full(n, -1, dtype=np.int64)
    position[b] = np.arange(nb)
    dofs = ReducedDofMap(
        model.dofs.n_nodes, model.dofs.n_pedestals, position=position, n_reduced=T.shape[1]
    )

    def project(A: np.ndarray, symmetric: bool) -> np.ndarray:
        P = T.T @ A @ T
        return 0.5 * (P + P.T) if symmetric else P

    same = {fl.name: getattr(model, fl.name) for fl in fields(RotorModel)}
    same.update(
        dofs=dofs,
        M=project(model.M, True),
        K=project(model.K, True),
        C=project(model.C, False),
        G=project(model.G, False),
        P=project(model.P, True),
        pinned=np.zeros(0, dtype=np.int64),
    )
    return ReducedModel(
        **same, full=model, T=T, n_boundary=nb, n_modes=nm, n_residual=nr, cutoff=cutoff,
        mode_frequencies=f,
    )  # fmt: skip
