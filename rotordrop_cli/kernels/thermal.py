"""Lumped thermal network of a backup bearing (beyond DyRoBeS): operators and the step.

Five nodes (journal, inner race, balls, outer race, housing) with heat
capacities C_i and conductances between neighbours and to ambient; with
theta = T - T_ambient the network is  C theta' = -K theta + b P(t),  P the
friction power of the contact, b its split (share s to the journal, 1 - s to
the inner race). With P held over a step of h, the update is exact:

    theta_{n+1} = Phi theta_n + Gam P,     int_step theta = Psi theta_n + Lam P,

from the matrix exponential of the augmented system [theta, int theta, P]
(computed once per step size, here in Python). The heat lost to ambient over
the step is g_amb . int theta, so heat stored + heat lost = friction work to
round-off (1^T K = g_amb^T: internal conductances conserve heat).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

from rotordrop_cli.kernels.jit import kernel

JOURNAL, INNER_RACE, BALLS, OUTER_RACE, HOUSING = range(5)
N_NODES = 5
NODE_NAMES = ("journal", "inner_race", "balls", "outer_race", "housing")


class Network(NamedTuple):
    """Physical data of one network (SI, temperatures as rises over ambient)."""

    capacity: np.ndarray  # (5,) J/K
    conductance: np.ndarray  # (5, 5) symmetric W/K between nodes (0 on the diagonal)
    to_ambient: np.ndarray  # (5,) W/K
    split: np.ndarray  # (5,) share of P into each node (sums to 1)


def chain_network(
    capacity: tuple[float, float, float, float, float],
    g_journal_ambient: float,
    g_inner_balls: float,
    g_balls_outer: float,
    g_outer_housing: float,
    g_housing_ambient: float,
    share_journal: float,
) -> Network:
    """The backup-bearing chain: journal | inner race - balls - outer race - housing."""
    g = np.zeros((N_NODES, N_NODES))
    for (i, j), v in {
        (INNER_RACE, BALLS): g_inner_balls,
        (BALLS, OUTER_RACE): g_balls_outer,
        (OUTER_RACE, HOUSING): g_outer_housing,
    }.items():
        g[i, j] = g[j, i] = v
    amb = np.zeros(N_NODES)
    amb[JOURNAL], amb[HOUSING] = g_journal_ambient, g_housing_ambient
    split = np.zeros(N_NODES)
    split[JOURNAL], split[INNER_RACE] = share_journal, 1.0 - share_journal
    return Network(np.array(capacity, dtype=float), g, amb, split)


def stiffness(net: Network) -> np.ndarray:
    """Conductance matrix K (W/K): K theta = heat flowing out of each node."""
    return np.diag(net.conductance.sum(axis=1) + net.to_ambient) - net.conductance


def step_operators(net: Network, h: float) -> tuple[np.ndarray, ...]:
    """(Phi, Gam, Psi, Lam) of the exact step of length h with P held over the step."""
    n = N_NODES
    A = -stiffness(net) / net.capacity[:, None]
    B = net.split / net.capacity
    M = np.zeros((2 * n + 1, 2 * n + 1))
    M[:n, :n] = A
    M[:n, 2 * n] = B
    M[n : 2 * n, :n] = np.eye(n)
    E = sla.expm(M * h)
    return (
        E[:n, :n].copy(),
        E[:n, 2 * n].copy(),
        E[n : 2 * n, :n].copy(),
        E[n : 2 * n, 2 * n].copy(),
    )


@kernel
def advance(
    theta: np.ndarray,
    scratch: np.ndarray,
    phi: np.ndarray,
    gam: np.ndarray,
    psi: np.ndarray,
    lam: np.ndarray,
    to_ambient: np.ndarray,
    power: float,
) -> float:
    """One exact step of the network in place (``scratch``: n floats); return the heat lost to
    ambient over the step [J]."""
    n = theta.shape[0]
    lost = 0.0
    for i in range(n):  # heat lost first: it uses theta at the start of the step
        s = lam[i] * power
        for j in range(n):
            s += psi[i, j] * theta[j]
        lost += to_ambient[i] * s
    for i in range(n):
        s = gam[i] * power
        for j in range(n):
            s += phi[i, j] * theta[j]
        scratch[i] = s
    for i in range(n):  # an explicit loop: a slice copy would allocate (no NRT in kernels)
        theta[i] = scratch[i]
    return lost
