"""Deck section ``[[ambs]]``: active magnetic bearings as equivalent stiffness (eq. 6), PID with
low-pass (eq. 7-8) or the nonlinear force-current model (eq. 9-10)."""

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from rotordrop_cli.deck.base import Int, Real, Strict, Text
from rotordrop_cli.deck.units import (
    Angle,
    AngularSpeed,
    Current,
    CurrentGain,
    DampingTable,
    Frequency,
    Length,
    Stiffness,
    StiffnessTable,
)


class AxisPID(Strict):
    """PID + first-order low-pass on one axis (paper eq. 7-8)."""

    cp: Real = Field(description="Proportional gain, A/m (current) or N/m (force)")
    ci: Real = Field(0.0, description="Integral gain, A/(m s) or N/(m s)")
    cd: Real = Field(0.0, description="Derivative gain, A s/m or N s/m")
    fc: Frequency = Field(description="Low-pass cut-off frequency")

    @model_validator(mode="after")
    def _check(self) -> "AxisPID":
        if self.fc <= 0:
            raise ValueError(f"low-pass cut-off fc must be > 0 (got {self.fc:g} Hz)")
        return self


class AMBStiffness(Strict):
    """AMB as equivalent stiffness and damping (paper eq. 6, Fig. 1)."""

    model: Literal["stiffness"] = "stiffness"
    speeds: list[AngularSpeed] | None = None
    kxx: StiffnessTable
    kyy: StiffnessTable
    cxx: DampingTable = 0.0
    cyy: DampingTable = 0.0

    @model_validator(mode="after")
    def _check(self) -> "AMBStiffness":
        n = None if self.speeds is None else len(self.speeds)
        for key in ("kxx", "kyy", "cxx", "cyy"):
            v = getattr(self, key)
            if isinstance(v, list):
                if n is None:
                    raise ValueError(f"{key} is a table, so give 'speeds'")
                if len(v) != n:
                    raise ValueError(f"{key} has {len(v)} values but 'speeds' has {n}")
        sp = self.speeds
        if sp is not None and (
            not sp or any(b <= a for a, b in zip(sp, sp[1:], strict=False)) or sp[0] < 0
        ):
            raise ValueError("speeds must be >= 0 and increase")
        return self


class AMBPID(Strict):
    """Linear PID AMB with low-pass (paper eq. 7-8), gains per axis.

    ``gains = "current"``: gains in A/m and the actuator force is
    ki * i_c - ks * x_b; ``gains = "force"``: gains already in N/m, ks and ki unused.
    """

    model: Literal["pid"] = "pid"
    gains: Literal["current", "force"] = "current"
    ks: Stiffness = Field(0.0, description="Open-loop negative stiffness magnitude (>= 0)")
    ki: CurrentGain = Field(0.0, description="Current gain")
    x: AxisPID
    y: AxisPID | None = Field(None, description="y-axis controller (default: same as x)")

    @model_validator(mode="after")
    def _check(self) -> "AMBPID":
        if self.ks < 0:
            raise ValueError(
                f"ks is the magnitude of the negative stiffness and must be >= 0 (got {self.ks:g})"
            )
        if self.gains == "current" and self.ki <= 0:
            raise ValueError(
                "gains = 'current' needs the current gain ki > 0 (N/A); "
                "give ki, or use gains = 'force' for gains in N/m"
            )
        if self.gains == "force" and (self.ks != 0 or self.ki != 0):
            raise ValueError(
                "gains = 'force' takes cp, ci, cd in N/m directly: remove ks and ki "
                "(or use gains = 'current')"
            )
        return self


class Coil(Strict):
    """Electromagnet data giving F_c = mu0 N^2 A cos(alpha) / 4 (one horseshoe, two poles)."""

    turns: Real = Field(gt=0, le=1e6, description="Turns N per magnet")
    pole_area: Real = Field(gt=0, le=100.0, description="Pole face area A in m^2")
    pole_angle: Angle = Field(0.3927, description="Half angle alpha between pole and axis")


class AMBForceCurrent(Strict):
    """Nonlinear force-current AMB (paper eq. 9-10), per axis a pair of opposing magnets.

    i1 = i_b,p - i_c, i2 = i_b,n + i_c clipped to [0, i_limit];
    F = F_c [(i1 / (g - x_b))^2 - (i2 / (g + x_b))^2].
    """

    model: Literal["force_current"] = "force_current"
    gap: Length = Field(description="Nominal magnetic air gap g")
    Fc: Real | None = Field(None, description="Force constant F_c in N m^2/A^2 (or give 'coil')")
    coil: Coil | None = Field(None, description="Coil/pole data to compute Fc from")
    bias_current: Current | None = Field(
        None,
        description="Nominal bias current i_b (default i_limit / 2); per-side bias "
        "currents that carry the static load follow from the static analysis",
    )
    i_limit: Current
    coil_time_constant: Real = Field(
        0.0, ge=0, description="L/R of the coils [s]: current decay after power loss (0: instant)"
    )
    slew_rate: Real | None = Field(None, gt=0, description="Amplifier slew-rate limit [A/s]")
    x: AxisPID
    y: AxisPID | None = None

    @model_validator(mode="after")
    def _check(self) -> "AMBForceCurrent":
        if self.coil is not None:
            if self.Fc is not None:
                raise ValueError("give Fc or coil, not both")
            c = self.coil
            mu0 = 4e-7 * math.pi
            fc = mu0 * c.turns**2 * c.pole_area * math.cos(c.pole_angle) / 4
            object.__setattr__(self, "Fc", fc)  # frozen model: Fc follows from the coil
        elif self.Fc is None:
            raise ValueError("give the force constant Fc or the coil data 'coil'")
        assert self.Fc is not None
        if not (self.gap > 0 and self.Fc > 0 and self.i_limit > 0):
            raise ValueError("gap, Fc and i_limit must be positive")
        if self.bias_current is not None and not 0 < self.bias_current < self.i_limit:
            raise ValueError(
                f"bias_current must be > 0 and below i_limit (got {self.bias_current:g} A)"
            )
        return self

    @property
    def nominal_bias(self) -> float:
        return self.bias_current if self.bias_current is not None else 0.5 * self.i_limit

    @property
    def capacity(self) -> float:
        """Load capacity: force with one magnet at i_limit, the other off, rotor centred [N]."""
        return self.Fc * self.i_limit**2 / self.gap**2


class AMB(Strict):
    """An active magnetic bearing: actuator station, sensor station, model."""

    name: Text
    station: Int
    sensor_station: Int | None = Field(None, description="Sensor station (default: station)")
    controller: Annotated[AMBStiffness | AMBPID | AMBForceCurrent, Field(discriminator="model")]
