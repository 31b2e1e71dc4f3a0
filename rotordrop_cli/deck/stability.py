"""Deck sections ``[analyses.stability]`` and ``[analyses.unbalance_response]``."""

import math
from typing import TYPE_CHECKING, Literal

from pydantic import Field, field_validator, model_validator

from rotordrop_cli.deck.base import Int, Strict
from rotordrop_cli.deck.units import AngularSpeed

if TYPE_CHECKING:  # numpy is imported where speeds are made (start-up of `validate`)
    import numpy as np

_RPM = 60.0 / (2.0 * math.pi)


class SpeedRange(Strict):
    """``n`` equally spaced spin speeds from ``start`` to ``stop`` (both included)."""

    start: AngularSpeed
    stop: AngularSpeed
    n: Int = Field(ge=2, le=100000, description="Number of speeds (>= 2)")

    @model_validator(mode="after")
    def _check(self) -> "SpeedRange":
        if self.start < 0:
            raise ValueError(f"start must be >= 0 (got {self.start * _RPM:g} rpm)")
        if self.stop <= self.start:
            raise ValueError(
                f"stop ({self.stop * _RPM:g} rpm) must exceed start ({self.start * _RPM:g} rpm)"
            )
        return self


def _check_speed_list(v: list[float] | None, what: str = "speeds") -> list[float] | None:
    if v is None:
        return v
    if len(v) == 0:
        raise ValueError(f"the list of {what} is empty; give at least one speed, e.g. ['0 rpm']")
    for i, s in enumerate(v):
        if s < 0:
            raise ValueError(f"speed [{i}] is negative ({s * _RPM:g} rpm); speeds must be >= 0")
    if any(b <= a for a, b in zip(v, v[1:], strict=False)):
        raise ValueError(f"{what} must increase")
    return v


class _SpeedSweep(Strict):
    speeds: list[AngularSpeed] | None = Field(
        None, description="Spin speeds, increasing, >= 0 (give speeds or speed_range)"
    )
    speed_range: SpeedRange | None = Field(None, description="Alternative to speeds")

    @field_validator("speeds")
    @classmethod
    def _speeds(cls, v: list[float] | None) -> list[float] | None:
        return _check_speed_list(v)

    @model_validator(mode="after")
    def _one_of(self) -> "_SpeedSweep":
        if (self.speeds is None) == (self.speed_range is None):
            raise ValueError(
                "give exactly one of 'speeds' (a list) or 'speed_range' = {start, stop, n}"
            )
        return self

    def speed_values(self) -> "np.ndarray":
        """The spin speeds [rad/s], shape (n,)."""
        import numpy as np

        if self.speeds is not None:
            return np.array(self.speeds, dtype=float)
        r = self.speed_range
        assert r is not None
        return np.linspace(r.start, r.stop, r.n)


def _synchronous_only() -> list[int]:
    """Default excitation orders: the 1 x line (a module function, not a lambda: the deck's
    core schema is pickled by :mod:`rotordrop_cli.deck.schema_cache`)."""
    return [1]


class StabilityAnalysis(_SpeedSweep):
    """Damped eigenvalues vs spin speed: Campbell diagram, log decrement, whirl, stability."""

    n_modes: Int = Field(
        12, ge=1, le=200, description="Number of modes (lowest damped frequencies) to track"
    )
    nx_lines: list[Int] = Field(
        default_factory=_synchronous_only,
        description="Excitation orders n of the n x spin-speed lines (1 = synchronous)",
    )
    mode_shape_speeds: list[AngularSpeed] = Field(
        default_factory=list, description="Spin speeds at which to plot precessional mode shapes"
    )
    plot_modes: Int = Field(
        4, ge=0, le=200, description="Precessional mode-shape plots per mode_shape_speed"
    )
    solver: Literal["auto", "dense", "arnoldi"] = Field(
        "auto",
        description="Eigen-solver: dense (every eigenvalue), arnoldi (shift-invert, the "
        "lowest modes only; fast on large models), auto (arnoldi above 160 states)",
    )

    @field_validator("nx_lines")
    @classmethod
    def _nx(cls, v: list[int]) -> list[int]:
        if any(n < 1 for n in v):
            raise ValueError("orders must be integers >= 1")
        return v

    @field_validator("mode_shape_speeds")
    @classmethod
    def _shape_speeds(cls, v: list[float]) -> list[float]:
        for i, s in enumerate(v):
            if s < 0:
                raise ValueError(f"speed [{i}] is negative ({s * _RPM:g} rpm); speeds must be >= 0")
        return v


class UnbalanceResponse(_SpeedSweep):
    """Steady synchronous response to the deck's [[imbalances]] vs spin speed (Bode)."""

    stations: list[Int] | None = Field(
        None,
        description="Stations to report (default: imbalance, bearing and AMB stations)",
    )
    forces: list[str] | None = Field(
        None, description="Bearings/AMBs whose transmitted force is reported (default: all)"
    )
    operating_range: tuple[AngularSpeed, AngularSpeed] | None = Field(
        None,
        description="Minimum operating and maximum continuous speed (API 617 separation margins)",
    )

    @model_validator(mode="after")
    def _range(self) -> "UnbalanceResponse":
        r = self.operating_range
        if r is not None and not 0 <= r[0] <= r[1]:
            raise ValueError("operating_range: need 0 <= minimum <= maximum continuous speed")
        return self
