"""Deck section ``[analyses.transient]``: the nonlinear drop transient."""

from typing import Annotated, Literal

from pydantic import Field, model_validator

from rotordrop_cli.deck.base import Int, Real, Strict
from rotordrop_cli.deck.units import (
    Acceleration,
    Angle,
    AngularAcceleration,
    AngularSpeed,
    Force,
    Frequency,
    Inertia,
    Length,
    Time,
    Torque,
    Unbalance,
)


class ConstantSpeed(Strict):
    kind: Literal["constant"] = "constant"
    speed: AngularSpeed


class LinearSpeed(Strict):
    """Linear change from ``start`` to ``end`` over ``duration`` (or at ``rate``), then held."""

    kind: Literal["linear"] = "linear"
    start: AngularSpeed
    end: AngularSpeed | None = None
    duration: Time | None = None
    rate: AngularAcceleration | None = Field(None, description="dOmega/dt (negative to slow)")
    t_start: Time = Field(0.0, description="Time at which the change starts")

    @model_validator(mode="after")
    def _check(self) -> "LinearSpeed":
        if self.rate is None and (self.end is None or self.duration is None):
            raise ValueError("give 'end' and 'duration', or 'rate'")
        if self.rate is not None and (self.end is not None or self.duration is not None):
            raise ValueError("give either 'rate' or 'end' with 'duration', not both")
        if self.duration is not None and self.duration <= 0:
            raise ValueError("duration must be > 0")
        return self

    @property
    def slope(self) -> float:
        if self.rate is not None:
            return self.rate
        return (float(self.end) - self.start) / float(self.duration)  # type: ignore[arg-type]

    @property
    def t_end(self) -> float:
        if self.rate is not None:
            return float("inf")
        return self.t_start + float(self.duration)  # type: ignore[arg-type]


class CoastDown(Strict):
    """Speed from the torque balance J dOmega/dt = -(T0 + c1 Omega + c2 Omega^2) - T_friction.

    T_friction is the friction torque of the auxiliary bearings, so a rub slows the rotor.
    """

    kind: Literal["coastdown"] = "coastdown"
    start: AngularSpeed
    drag_constant: Torque = 0.0
    drag_viscous: Real = Field(0.0, ge=0, description="c1 in N m s/rad")
    drag_quadratic: Real = Field(0.0, ge=0, description="c2 in N m s^2/rad^2")
    polar_inertia: Inertia | None = Field(None, description="Default: rotor polar inertia")


class TableSpeed(Strict):
    """Speed table (t, speed), linear in between, held after the last point."""

    kind: Literal["table"] = "table"
    times: list[Time] = Field(min_length=2)
    speeds: list[AngularSpeed] = Field(min_length=2)

    @model_validator(mode="after")
    def _check(self) -> "TableSpeed":
        if len(self.times) != len(self.speeds):
            raise ValueError("times and speeds must have the same length")
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError("times must increase")
        return self


SpeedProfile = Annotated[
    ConstantSpeed | LinearSpeed | CoastDown | TableSpeed, Field(discriminator="kind")
]


class Drop(Strict):
    """AMB power loss: which AMBs drop, when, and how their preload decays."""

    time: Time = Field(0.0, description="Time of power loss")
    ambs: list[str] | Literal["all"] = Field("all", description="Names of AMBs that lose power")
    decay_time: Time = Field(0.0, description="Preload decay time constant (0 = instantly)")

    @model_validator(mode="after")
    def _check(self) -> "Drop":
        if self.time < 0 or self.decay_time < 0:
            raise ValueError("time and decay_time must be >= 0")
        return self


class BladeLoss(Strict):
    """An imbalance added at ``time`` (blade loss), with its own angle."""

    station: Int
    amount: Unbalance
    angle: Angle = 0.0
    time: Time = 0.0


class Shock(Strict):
    """Load acceleration table added to gravity: F = M (g + a(t)), linear in between."""

    times: list[Time] = Field(min_length=2)
    ax: list[Acceleration]
    ay: list[Acceleration]

    @model_validator(mode="after")
    def _check(self) -> "Shock":
        if not len(self.times) == len(self.ax) == len(self.ay):
            raise ValueError("times, ax and ay must have the same length")
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError("times must increase")
        return self


class AMBEvent(Strict):
    """Power loss or restoration of a force-current AMB (or one of its axes) at a time."""

    time: Time
    amb: str
    action: Literal["power_off", "power_on"]
    axis: Literal["both", "x", "y"] = "both"


class StaticLoadStep(Strict):
    """A load at a station switched on at ``time``, rising linearly over ``ramp`` (overloads)."""

    station: Int
    fx: Force = 0.0
    fy: Force = 0.0
    time: Time = 0.0
    ramp: Time = Field(0.0, description="Rise time to the full load (0: a step)")


class OutputThinning(Strict):
    """Store every ``stride``-th step from ``time`` on (long runs: full-rate rows for the
    first seconds after the drop, then thinned), but rows at ``output_stride`` inside
    windows around later events (contact onsets, force peaks, AMB and load events, the
    end of the run; analyses/transient/event_rows.py); the full-rate statistics are
    unaffected."""

    time: Time = Field(description="Time from which the thinned stride applies")
    stride: Int = Field(ge=1, description="Store every N-th step from then on")
    event_window: Time = Field(
        0.02,
        ge=0,
        description="Half-width of the full-rate window around each event after 'time' "
        "(rows at output_stride from this before to this after the event) [s]; default "
        "20 ms; 0 switches event rows off (every stride-th step only)",
    )
    event_force: Real = Field(
        2.0,
        gt=0,
        description="A normal force above this multiple of the bearing's static load is "
        "an event (default 2.0; besides contact onsets after event_window without contact)",
    )
    event_budget: Time = Field(
        2.0,
        gt=0,
        description="Total length of event windows after 'time', at most [s] (default "
        "2 s); later events are counted (events_not_kept) but thinned",
    )

    @model_validator(mode="after")
    def _check(self) -> "OutputThinning":
        if self.time < 0:
            raise ValueError(f"time must be >= 0 (got {self.time:g} s)")
        return self


class AdaptiveStep(Strict):
    """Step size control (newmark): steps of dt x 2^j up to ``dt_max``, from a local error
    estimate of every step (README "Adaptive time stepping")."""

    dt_max: Time = Field(description="Largest step; dt_max / dt a power of two (2 .. 64)")
    tolerance: Real = Field(
        1e-4,
        gt=0,
        le=0.1,
        description="Local displacement error allowed per step at the journals (contact and "
        "AMB DOFs), as a fraction of the smallest auxiliary-bearing clearance: "
        "|beta - 1/6| dt^2 max|a_n+1 - a_n| (Zienkiewicz-Xie); a step above it is redone "
        "at half the step, and the step doubles after calm_steps steps below tolerance / 16",
    )
    calm_steps: Int = Field(
        50, ge=1, description="Steps below tolerance / 16 before the step doubles"
    )


class Reduction(Strict):
    """Craig-Bampton reduced model of the transient (README "Reduced model"): the x and y
    of every station a nonlinear or speed-dependent force acts on are kept, the rest of the
    rotor is its fixed-interface modes up to ``cutoff`` plus static residual vectors."""

    cutoff: Frequency = Field(
        description="Keep the fixed-interface modes (retained stations held) up to this "
        "frequency; the run's summary reports the error of the reduced model's natural "
        "frequencies on the aux bearings below cutoff / 3 against the full model"
    )
    max_modes: Int = Field(400, ge=0, le=10000, description="At most this many modes")

    @model_validator(mode="after")
    def _check(self) -> "Reduction":
        if not self.cutoff > 0:
            raise ValueError(f"cutoff must be > 0 (got {self.cutoff:g} Hz)")
        return self


class TransientAnalysis(Strict):
    """Nonlinear drop transient (paper eq. 29-45)."""

    t_end: Time
    dt: Time = Field(1e-5, description="Time step")
    method: Literal["newmark", "wilson", "rk4"] = "newmark"
    beta: Real = Field(0.25, gt=0, le=0.5, description="Newmark beta (0.25: average acceleration)")
    gamma: Real = Field(0.5, ge=0.5, le=1.0, description="Newmark gamma")
    theta: Real = Field(1.4, ge=1.0, le=2.0, description="Wilson theta (method = 'wilson')")
    output_stride: Int = Field(10, ge=1, description="Store every N-th step")
    output_stride_after: OutputThinning | None = Field(
        None, description="A larger stride from a time on (long runs, spin-downs)"
    )
    adaptive: AdaptiveStep | None = Field(
        None,
        description="Step size control between dt and adaptive.dt_max (newmark only); "
        "default: the fixed step dt",
    )
    reduction: Reduction | None = Field(
        None,
        description="Run on a Craig-Bampton reduced model (faster; accuracy reported in "
        "the summary); default: the full finite-element model",
    )
    checkpoint_every: Time | None = Field(
        None,
        description="Write a resumable checkpoint every this much simulated time "
        "(<out>/<deck>.checkpoint.h5; 'rotordrop run --resume' continues from it, "
        "bit-identical to an uninterrupted run); default: no checkpoints",
    )
    stop_speed: AngularSpeed | None = Field(
        None,
        description="End the run (status 'ok') when |Omega| falls below this (a spin-down "
        "to rest; t_end is then the longest it may take)",
    )
    speed: SpeedProfile
    drop: Drop = Drop.model_construct()
    initial: Literal["centred", "static", "steady"] = Field(
        "centred",
        description="'centred': rotor at the bearing centres (paper worst case); 'static': "
        "static equilibrium on the AMBs; 'steady': static plus the synchronous unbalance "
        "response at the start speed (imbalance acting from t = 0)",
    )
    blade_loss: list[BladeLoss] = Field(default_factory=list)
    loads: list[StaticLoadStep] = Field(default_factory=list)
    amb_events: list[AMBEvent] = Field(default_factory=list)
    shock: Shock | None = None
    newton_rtol: Real = Field(1e-9, gt=0, description="Newton: relative tolerance on q")
    newton_atol: Length = Field(1e-13, gt=0, description="Newton: absolute tolerance on q")
    newton_max_iter: Int = Field(30, ge=2, le=1000)
    max_halvings: Int = Field(6, ge=0, le=30, description="Step halvings when Newton fails")
    speed_tolerance: Real = Field(
        1e-2,
        ge=0,
        le=0.05,
        description="Refactor the effective matrix when speed moved by this "
        "fraction, 0-0.05 (the change of the gyroscopic terms and of the bearing and AMB "
        "coefficients since is applied on the right-hand side, predicted and corrected at the "
        "solved state by a fixed-point pass: one more solve per step while the speed changes)",
    )
    contact_ramp: Length = Field(
        1e-6, ge=0, description="Contact damping ramps in over this penetration (0 = jump)"
    )
    divergence_factor: Real = Field(
        5.0, gt=1, description="Diverged when a radial excursion exceeds this times its clearance"
    )

    @model_validator(mode="after")
    def _check(self) -> "TransientAnalysis":
        if self.t_end <= 0:
            raise ValueError("t_end must be > 0")
        if self.dt <= 0:
            raise ValueError(f"dt must be > 0 (got {self.dt:g} s)")
        if self.dt > self.t_end:
            raise ValueError(f"dt ({self.dt:g} s) is larger than the run (t_end {self.t_end:g} s)")
        if self.adaptive is not None:
            self._check_adaptive(self.adaptive)
        thin = self.output_stride_after
        if thin is not None and thin.event_window > 0:
            if thin.stride % self.output_stride:
                raise ValueError(
                    f"output_stride_after.stride ({thin.stride}) must be a multiple of "
                    f"output_stride ({self.output_stride}) with event rows (or set "
                    "output_stride_after.event_window = 0)"
                )
            if thin.event_window < self.output_stride * self.dt:
                raise ValueError(
                    f"output_stride_after.event_window ({thin.event_window:g} s) is shorter "
                    f"than one output row interval (output_stride x dt = "
                    f"{self.output_stride * self.dt:g} s); give a longer one or 0 (off)"
                )
        if self.checkpoint_every is not None and not self.checkpoint_every > 0:
            raise ValueError(f"checkpoint_every must be > 0 (got {self.checkpoint_every:g} s)")
        if self.stop_speed is not None:
            start = _start_speed(self.speed)
            if not self.stop_speed > 0:
                raise ValueError(f"stop_speed must be > 0 (got {self.stop_speed:g} rad/s)")
            if self.stop_speed >= abs(start):
                raise ValueError(
                    f"stop_speed ({self.stop_speed:g} rad/s) must be below the start speed "
                    f"({abs(start):g} rad/s)"
                )
        return self

    def _check_adaptive(self, ad: AdaptiveStep) -> "None":
        if self.method != "newmark":
            raise ValueError(
                f"adaptive: step size control needs method = 'newmark' (its local error "
                f"estimate), not '{self.method}'"
            )
        ratio = ad.dt_max / self.dt
        r = round(ratio)
        if not (abs(ratio - r) <= 1e-9 * ratio and r in RATIOS):
            raise ValueError(
                f"adaptive.dt_max ({ad.dt_max:g} s) must be dt ({self.dt:g} s) times 2, 4, 8, "
                f"16, 32 or 64 (got {ratio:g})"
            )
        if ad.dt_max > self.t_end:
            raise ValueError(f"adaptive.dt_max ({ad.dt_max:g} s) is longer than t_end")

    @property
    def max_ratio(self) -> int:
        """dt_max / dt (1: the fixed step)."""
        return 1 if self.adaptive is None else round(self.adaptive.dt_max / self.dt)


RATIOS = (2, 4, 8, 16, 32, 64)  # allowed dt_max / dt


def _start_speed(sp: ConstantSpeed | LinearSpeed | CoastDown | TableSpeed) -> float:
    if isinstance(sp, ConstantSpeed):
        return sp.speed
    if isinstance(sp, TableSpeed):
        return sp.speeds[0]
    return sp.start
