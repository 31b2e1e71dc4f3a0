"""Deck section ``[assessment]``: the criteria of the drop verdict (README "Reading the verdict").

Every criterion is overridable; none passes by default. A bearing's peak force is
checked against its static load rating C0 (``[[aux_bearings]].ratings`` or
``[assessment.ratings."name"]``) or, without a rating, against
``peak_static_limit`` x its static load; with neither the verdict is
"inconclusive" naming what is missing.
"""

from typing import Literal

from pydantic import Field, model_validator

from rotordrop_cli.deck.base import Strict
from rotordrop_cli.deck.units import AngularSpeed, Force, Frequency, Time, _quantity

HeatCapacity = _quantity("J/K", "heat capacity")
Conductance = _quantity("W/K", "thermal conductance")

#: motion classes of a bearing over the final window (analyses/transient/verdict.py)
MotionClass = Literal[
    "no contact",
    "resting",
    "rolling/settled",
    "rattling/bouncing",
    "rub with forward whirl",
    "full-clearance forward whirl",
    "backward whirl",
    "diverged",
]
MOTION_CLASSES: tuple[str, ...] = MotionClass.__args__  # type: ignore[attr-defined]


class Rating(Strict):
    """Catalogue ratings of one backup bearing (as ``[[aux_bearings]].ratings``)."""

    static_load: Force | None = Field(None, description="Static load rating C0")
    dynamic_load: Force | None = Field(None, description="Dynamic load rating C")
    limiting_speed: AngularSpeed | None = Field(None, description="Limiting speed of the race")


class ThermalNetwork(Strict):
    """Lumped thermal network of each backup bearing, fed by the friction power.

    Nodes: journal (shaft), inner race, balls, outer race, housing; the friction
    power P = T v_slip goes ``share_shaft`` to the journal and the rest to the
    inner race. Conductances: journal-ambient, inner race-balls, balls-outer
    race, outer race-housing, housing-ambient. Temperatures in degC.
    """

    share_shaft: float = Field(0.5, ge=0.0, le=1.0, description="Share of the heat to the journal")
    ambient: float = Field(20.0, ge=-273.15, description="Ambient and initial temperature, degC")
    capacity_journal: HeatCapacity = Field(description="Heat capacity of the journal")
    capacity_inner_race: HeatCapacity
    capacity_balls: HeatCapacity
    capacity_outer_race: HeatCapacity
    capacity_housing: HeatCapacity
    g_journal_ambient: Conductance = 0.0
    g_inner_balls: Conductance
    g_balls_outer: Conductance
    g_outer_housing: Conductance
    g_housing_ambient: Conductance = 0.0
    thermal_growth: bool = Field(
        False,
        description="Let the journal's thermal growth (minus the inner race bore's) close the "
        "clearance during the run",
    )
    expansion_journal: float = Field(11.5e-6, ge=0.0, description="Expansion coefficient, 1/K")
    expansion_inner_race: float = Field(11.5e-6, ge=0.0, description="Expansion coefficient, 1/K")

    @model_validator(mode="after")
    def _check(self) -> "ThermalNetwork":
        for k in (
            "capacity_journal",
            "capacity_inner_race",
            "capacity_balls",
            "capacity_outer_race",
            "capacity_housing",
        ):
            if not getattr(self, k) > 0:
                raise ValueError(f"{k} must be > 0")
        for k in (
            "g_journal_ambient",
            "g_inner_balls",
            "g_balls_outer",
            "g_outer_housing",
            "g_housing_ambient",
        ):
            if not getattr(self, k) >= 0:
                raise ValueError(f"{k} must be >= 0")
        return self


def _calm_motion() -> list[MotionClass]:
    """Default allowed motion classes (a module function, not a lambda: the deck's core
    schema is pickled by :mod:`rotordrop_cli.deck.schema_cache`)."""
    return ["no contact", "resting", "rolling/settled"]


class Assessment(Strict):
    """Criteria and settings of the drop assessment (defaults never pass by themselves)."""

    ratings: dict[str, Rating] = Field(
        default_factory=dict,
        description="Ratings by auxiliary-bearing name (override [[aux_bearings]].ratings)",
    )
    peak_static_limit: float | None = Field(
        None, gt=1.0, description="Max peak force / static load where a bearing has no C0 rating"
    )
    allowed_motion: list[MotionClass] = Field(
        default_factory=_calm_motion,
        description="Motion classes accepted at the end of the run",
    )
    max_settle_time: Time | None = Field(
        None, gt=0, description="Each bearing must have settled this long after the drop"
    )
    max_temperature: float | None = Field(
        None, description="Max temperature of any node of the thermal network, degC"
    )
    window: Time | None = Field(
        None, gt=0, description="Final window of the motion classes (default min(0.1 s, t_end/4))"
    )
    hysteresis: float = Field(
        0.02,
        gt=0.0,
        lt=1.0,
        description="A new contact episode needs a lift-off by this fraction of the clearance",
    )
    force_band: tuple[float, float] = Field(
        (0.3, 3.0),
        description="Resting: the normal force stays below hi x static load and its mean over "
        "the window within [lo, hi] x static",
    )
    settle_radius: float = Field(
        0.15, gt=0.0, description="Rolling/settled: rms orbit about its mean below this x clearance"
    )
    mode_cutoff: Frequency | None = Field(
        None, gt=0, description="Highest mode dt must resolve (default 5 x the top spin frequency)"
    )
    allow_coarse_dt: bool = Field(False, description="Run even when dt > T/5 of a period")
    thermal: ThermalNetwork | None = None

    @model_validator(mode="after")
    def _check(self) -> "Assessment":
        lo, hi = self.force_band
        if not 0.0 <= lo < 1.0 < hi:
            raise ValueError(f"force_band must be [lo, hi] with 0 <= lo < 1 < hi (got {lo}, {hi})")
        if self.max_temperature is not None and self.thermal is None:
            raise ValueError("max_temperature needs the [assessment.thermal] network")
        return self
