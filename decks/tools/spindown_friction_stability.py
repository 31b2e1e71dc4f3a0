"""Linear stability of the NEDO rotor sliding on its fixed-race backup bearings.

An independent check of the spin-down divergence (decks/scenarios/nedo_spindown*.toml):
the rotor resting on the two auxiliary bearings with the journal sliding on the fixed race
(slip speed R Omega ~ 10-60 m/s >> friction_velocity: friction saturated, T = mu N) is
linearized about its resting point at the bottom of the clearance. With the contact
stiffness k (retainer layer), static normal load N0 and resting radius r = c + N0/k, the
contact forces on the shaft F = -N e_r - T e_t (kernels/contact.py, eq. 13-16) give, in
F = -K q - C q' at each bearing (x horizontal, y up, spin about +z):

    K_yy = k             (radial spring)
    K_xy = -mu k         (friction: dT = mu dN = mu k (-dy), acting along -x)
    K_xx = N0 / r        (the normal force turning with the journal: the pendulum)
    K_yx = mu N0 / r     (the friction force turning with it)
    C_xx = C_yy = c      (vector damping in contact)

The AMBs are off (removed). The damped modes vs spin speed (analyses/stability.py) show
which mode the friction cross-coupling K_xy destabilizes and from which speed.

    python decks/tools/spindown_friction_stability.py [k] [mu] [c]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from rotordrop_cli.analyses.stability import damped_modes
from rotordrop_cli.deck import load_deck
from rotordrop_cli.deck.loader import parse_deck
from rotordrop_cli.model import compile_model

DECK = Path(__file__).resolve().parents[1] / "nedo.toml"
RPM = math.pi / 30
N0 = 127.3  # N, static load per bearing (decks/nedo.toml)
C = 100e-6  # m, clearance


def resting_model(k: float, mu: float, c: float):  # noqa: ANN201
    import tomli_w

    d = load_deck(DECK).deck.model_dump(mode="json", exclude_none=True)
    r = C + N0 / k
    d["ambs"] = []
    d["analyses"] = {}
    d["bearings"] = [
        {
            "name": a["name"],
            "station": a["station"],
            "kxx": N0 / r,
            "kxy": -mu * k,
            "kyx": mu * N0 / r,
            "kyy": k,
            "cxx": c,
            "cyy": c,
        }
        for a in d["aux_bearings"]
    ]
    d["aux_bearings"] = []
    return compile_model(parse_deck(tomli_w.dumps(d), "toml", "resting"))


def scan(k: float, mu: float, c: float, speeds_rpm: np.ndarray) -> list[str]:
    model = resting_model(k, mu, c)
    out = [f"k = {k:g} N/m, mu = {mu:g}, c = {c:g} N s/m"]
    for rpm in speeds_rpm:
        m = damped_modes(model, rpm * RPM, n_modes=8)
        i = int(np.argmax(m.s.real))
        out.append(
            f"  {rpm:6.0f} rpm: max Re s {m.s.real[i]:+9.2f} 1/s,"
            f" mode {m.s.imag[i] / 2 / math.pi:7.1f} Hz"
            f" whirl {'fwd' if m.whirl_ratio[i] > 0 else 'bwd'} (ratio {m.whirl_ratio[i]:+.2f}),"
            f" log dec {m.log_dec[i]:+.4f}; lowest modes "
            + " ".join(
                f"{f:.0f}{'f' if w > 0 else 'b'}({ld:+.3f})"
                for f, w, ld in zip(
                    m.s.imag[:5] / 2 / math.pi, m.whirl_ratio[:5], m.log_dec[:5], strict=False
                )
            )
        )
    return out


if __name__ == "__main__":
    k = float(sys.argv[1]) if len(sys.argv) > 1 else 1e7
    mu = float(sys.argv[2]) if len(sys.argv) > 2 else 0.1
    c = float(sys.argv[3]) if len(sys.argv) > 3 else 100.0
    speeds = np.array([0, 2500, 5000, 7500, 10000, 15000, 20000, 25000, 30000, 40000, 50000.0])
    print("\n".join(scan(k, mu, c, speeds)))
