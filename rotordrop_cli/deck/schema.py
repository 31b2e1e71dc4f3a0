"""The deck schema (pydantic v2).

Sections mirror the input file. Every model forbids unknown keys; physical
quantities are converted to SI on load (see :mod:`rotordrop_cli.deck.units`).
Stations are numbered 1..N over all shafts in deck order, as in DyRoBeS:
element *i* of a shaft joins its stations *i* and *i+1*; the next shaft's
first station follows the previous shaft's last one.

The schema knows nothing of solvers: :mod:`rotordrop_cli.model` translates it.
"""

from typing import Any, Literal

from pydantic import Field, GetCoreSchemaHandler, model_validator
from pydantic_core import CoreSchema

from rotordrop_cli.deck import schema_cache
from rotordrop_cli.deck.amb import AMB, AMBForceCurrent
from rotordrop_cli.deck.assessment import Assessment
from rotordrop_cli.deck.aux_bearing import (
    AuxBearing,
)
from rotordrop_cli.deck.base import Bool, Int, Real, Strict, Text
from rotordrop_cli.deck.shaft import Disk, Shaft
from rotordrop_cli.deck.stability import StabilityAnalysis, UnbalanceResponse
from rotordrop_cli.deck.transient import TransientAnalysis
from rotordrop_cli.deck.units import (
    Acceleration,
    Angle,
    AngularDamping,
    AngularSpeed,
    AngularStiffness,
    Damping,
    DampingTable,
    Density,
    Force,
    Mass,
    Pressure,
    Stiffness,
    StiffnessTable,
    Unbalance,
)

SCHEMA_VERSION = 1


class Meta(Strict):
    title: Text = Field(
        max_length=300, description="Machine or case name, shown on plots and in the summary."
    )
    description: str = Field("", max_length=20_000)
    author: str = Field("", max_length=300)


class Material(Strict):
    name: Text
    E: Pressure = Field(description="Young's modulus")
    G: Pressure | None = Field(None, description="Shear modulus (give G or nu)")
    nu: Real | None = Field(None, description="Poisson's ratio (give G or nu)", gt=-1.0, lt=0.5)
    density: Density
    damping_beta: Real = Field(
        0.0,
        ge=0,
        description="Stiffness-proportional material damping beta [s]: C = beta K "
        "of the shaft elements (stationary-frame approximation)",
    )

    @model_validator(mode="after")
    def _check(self) -> "Material":
        if (self.G is None) == (self.nu is None):
            raise ValueError(f"material '{self.name}': give exactly one of G or nu")
        if self.E <= 0 or self.density <= 0 or (self.G is not None and self.G <= 0):
            raise ValueError(f"material '{self.name}': E, G and density must be positive")
        return self

    @property
    def shear_modulus(self) -> float:
        return self.G if self.G is not None else self.E / (2.0 * (1.0 + float(self.nu)))

    @property
    def poisson(self) -> float:
        return self.nu if self.nu is not None else self.E / (2.0 * float(self.G)) - 1.0


class Pedestal(Strict):
    """Support mass between a bearing and ground (2 DOF: x, y)."""

    mass: Mass
    kxx: Stiffness
    kyy: Stiffness
    cxx: Damping = 0.0
    cyy: Damping = 0.0

    @model_validator(mode="after")
    def _check(self) -> "Pedestal":
        if self.mass <= 0 or self.kxx <= 0 or self.kyy <= 0:
            raise ValueError("pedestal mass and stiffness must be positive")
        return self


Coefficient = StiffnessTable
DampCoefficient = DampingTable


class Bearing(Strict):
    """Linear bearing or support: F = -K q - C q' at a station.

    Each coefficient is a number or a list over ``speeds`` (linear
    interpolation, held constant outside the table). ``rigid = true`` pins
    the station's x and y instead.
    """

    name: Text
    station: Int
    rigid: Bool = False
    speeds: list[AngularSpeed] | None = None
    kxx: Coefficient = 0.0
    kxy: Coefficient = 0.0
    kyx: Coefficient = 0.0
    kyy: Coefficient = 0.0
    cxx: DampCoefficient = 0.0
    cxy: DampCoefficient = 0.0
    cyx: DampCoefficient = 0.0
    cyy: DampCoefficient = 0.0
    pedestal: Pedestal | None = None

    @model_validator(mode="after")
    def _check(self) -> "Bearing":
        n = None if self.speeds is None else len(self.speeds)
        for key in ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"):
            v = getattr(self, key)
            if isinstance(v, list):
                if n is None:
                    raise ValueError(f"bearing '{self.name}': {key} is a table, so give 'speeds'")
                if len(v) != n:
                    raise ValueError(
                        f"bearing '{self.name}': {key} has {len(v)} values but 'speeds' has {n}"
                    )
        sp = self.speeds
        if sp is not None and any(b <= a for a, b in zip(sp, sp[1:], strict=False)):
            raise ValueError(f"bearing '{self.name}': speeds must increase")
        if self.rigid and self.pedestal is not None:
            raise ValueError(f"bearing '{self.name}': a rigid bearing cannot have a pedestal")
        return self


class Coupling(Strict):
    """Joins two stations of different shafts (trains).

    ``kind = "rigid"`` makes the two stations one node; ``"flexible"`` adds
    lateral and angular springs between them.
    """

    name: Text = ""
    station_a: Int
    station_b: Int
    kind: Literal["rigid", "flexible"] = "rigid"
    k_lateral: Stiffness = 0.0
    k_angular: AngularStiffness = 0.0
    c_lateral: Damping = 0.0
    c_angular: AngularDamping = 0.0


class Imbalance(Strict):
    station: Int
    amount: Unbalance = Field(description="m*e, e.g. '1.0 oz*in'")
    angle: Angle = 0.0


class Environment(Strict):
    gravity: tuple[Acceleration, Acceleration] = Field(
        (0.0, -9.80665), description="Gravity acceleration (gx, gy)"
    )


class StaticLoad(Strict):
    station: Int
    fx: Force = 0.0
    fy: Force = 0.0


class StaticAnalysis(Strict):
    """Static deflection and bearing loads under gravity (and static loads)."""

    constrain_stations: list[Int] | None = Field(
        None,
        description=(
            "Pin x, y at these stations instead of the bearings and AMBs "
            "(the 'constrained' static deflection). Default: AMB stations held "
            "centred, linear bearings elastic."
        ),
    )
    loads: list[StaticLoad] = Field(default_factory=list)


class CriticalSpeedMap(Strict):
    """Undamped synchronous critical speeds vs bearing stiffness."""

    stations: list[Int] | None = Field(
        None, description="Stations where the swept stiffness acts (default: every bearing/AMB)"
    )
    k_min: Stiffness = 1e5
    k_max: Stiffness = 1e10
    n_points: Int = Field(50, ge=2, le=2000)
    n_modes: Int = Field(4, ge=1, le=50)
    gyroscopics: Bool = Field(True, description="Synchronous forward whirl gyroscopics")
    mode_shape_stiffness: list[Stiffness] = Field(
        default_factory=list, description="Stiffness values at which to report mode shapes"
    )
    n_free_free: Int = Field(3, ge=1, le=50)
    solver: Literal["auto", "dense", "sparse"] = Field(
        "auto",
        description="Eigen-solver: dense (every mode), sparse (banded shift-invert Arnoldi, the "
        "lowest modes only; fast on large models), auto (sparse above 160 DOFs per plane)",
    )

    @model_validator(mode="after")
    def _check(self) -> "CriticalSpeedMap":
        if not 0 < self.k_min < self.k_max:
            raise ValueError("need 0 < k_min < k_max")
        return self


class Analyses(Strict):
    static: StaticAnalysis | None = None
    critical_speed_map: CriticalSpeedMap | None = None
    transient: TransientAnalysis | None = None
    stability: StabilityAnalysis | None = None
    unbalance_response: UnbalanceResponse | None = None


class SweepSection(Strict):
    """``[sweep]``: parameters for ``rotordrop sweep`` (ignored by ``rotordrop run``).

    ``set`` maps a deck path or alias to values in the ``--set`` syntax
    ("10000:50000:21 rpm", "0.05,0.1") or a list; see README "Sweeps".
    """

    sample: Literal["grid", "lhs", "random"] = "grid"
    samples: Int | None = Field(None, ge=1, le=1_000_000, description="lhs/random: number of cases")
    seed: Int = Field(0, ge=0, le=2**32 - 1)
    set: dict[str, str | Real | list[str | Real]] = Field(default_factory=dict)


class Deck(Strict):
    """A complete rotordrop input deck."""

    schema_version: Literal[1] = SCHEMA_VERSION
    meta: Meta
    materials: list[Material] = Field(min_length=1)
    shafts: list[Shaft] = Field(min_length=1)
    disks: list[Disk] = Field(default_factory=list)
    bearings: list[Bearing] = Field(default_factory=list)
    couplings: list[Coupling] = Field(default_factory=list)
    ambs: list[AMB] = Field(default_factory=list)
    aux_bearings: list[AuxBearing] = Field(default_factory=list)
    imbalances: list[Imbalance] = Field(default_factory=list)
    environment: Environment = Environment.model_construct()
    analyses: Analyses = Analyses.model_construct()
    sweep: SweepSection | None = None
    assessment: Assessment = Assessment.model_construct()

    @classmethod
    def __get_pydantic_core_schema__(
        cls, source: Any, handler: GetCoreSchemaHandler
    ) -> "CoreSchema":
        """The core schema kept by :mod:`~rotordrop_cli.deck.schema_cache` when it is current,
        else pydantic's own (start-up: generating it is most of ``rotordrop validate``)."""
        cached = schema_cache.load()
        return cached if cached is not None else handler(source)

    @classmethod
    def __pydantic_on_complete__(cls) -> "None":
        schema_cache.save(cls.__pydantic_core_schema__)

    @property
    def n_stations(self) -> int:
        return sum(len(s.elements) + 1 for s in self.shafts)

    def shaft_stations(self) -> list[range]:
        """1-based station numbers of each shaft."""
        out, first = [], 1
        for s in self.shafts:
            out.append(range(first, first + len(s.elements) + 1))
            first += len(s.elements) + 1
        return out

    @model_validator(mode="after")
    def _cross_references(self) -> "Deck":
        """Checks across sections; messages name the deck location."""
        names = [m.name for m in self.materials]
        if len(set(names)) != len(names):
            raise ValueError("materials: material names must be unique")
        for i, shaft in enumerate(self.shafts):
            for j, el in enumerate(shaft.elements):
                for key in ("material", "mass_material"):
                    mat = getattr(el, key)
                    if mat is not None and mat not in names:
                        raise ValueError(
                            f"shafts[{i}].elements[{shaft.written_index(j)}].{key}: material "
                            f"'{mat}' is not defined; add it under [[materials]] or use one "
                            f"of {names}"
                        )
        density = {m.name: m.density for m in self.materials}
        for i, d in enumerate(self.disks):
            if d.material is not None:
                if d.material not in density:
                    raise ValueError(
                        f"disks[{i}].material: material '{d.material}' is not defined; "
                        f"add it under [[materials]] or use one of {names}"
                    )
                d.with_density(density[d.material])
        n = self.n_stations
        where = f"stations are 1..{n}"

        def check_station(loc: str, st: int) -> "None":
            if not 1 <= st <= n:
                raise ValueError(f"{loc}: station {st} does not exist ({where})")

        for i, d in enumerate(self.disks):
            check_station(f"disks[{i}].station", d.station)
        for i, b in enumerate(self.bearings):
            check_station(f"bearings[{i}].station", b.station)
        for i, a in enumerate(self.ambs):
            check_station(f"ambs[{i}].station", a.station)
            if a.sensor_station is not None:
                check_station(f"ambs[{i}].sensor_station", a.sensor_station)
        for i, a in enumerate(self.aux_bearings):
            check_station(f"aux_bearings[{i}].station", a.station)
        for i, u in enumerate(self.imbalances):
            check_station(f"imbalances[{i}].station", u.station)
        shaft_of = {st: k for k, rng in enumerate(self.shaft_stations()) for st in rng}
        for i, c in enumerate(self.couplings):
            check_station(f"couplings[{i}].station_a", c.station_a)
            check_station(f"couplings[{i}].station_b", c.station_b)
            if shaft_of[c.station_a] == shaft_of[c.station_b]:
                raise ValueError(
                    f"couplings[{i}]: stations {c.station_a} and {c.station_b} are on the same "
                    "shaft; a coupling joins two shafts"
                )
        for kind, items in (
            ("bearings", self.bearings),
            ("ambs", self.ambs),
            ("aux_bearings", self.aux_bearings),
        ):
            seen = [x.name for x in items]
            if len(set(seen)) != len(seen):
                raise ValueError(f"{kind}: names must be unique")
        st = self.analyses.static
        if st is not None:
            for i, s in enumerate(st.constrain_stations or []):
                check_station(f"analyses.static.constrain_stations[{i}]", s)
            for i, ld in enumerate(st.loads):
                check_station(f"analyses.static.loads[{i}].station", ld.station)
        cs = self.analyses.critical_speed_map
        if cs is not None:
            if cs.stations is not None:
                for i, s in enumerate(cs.stations):
                    check_station(f"analyses.critical_speed_map.stations[{i}]", s)
            elif not self.bearings and not self.ambs:
                raise ValueError(
                    "analyses.critical_speed_map.stations: the deck has no bearings or AMBs; "
                    "list the stations where the swept stiffness acts"
                )
        if self.analyses.transient is not None:
            self._check_transient(self.analyses.transient, check_station)
        if self.analyses.unbalance_response is not None:
            self._check_unbalance(self.analyses.unbalance_response, check_station)
        return self

    def _check_unbalance(self, ur: UnbalanceResponse, check_station: object) -> "None":
        loc = "analyses.unbalance_response"
        if not self.imbalances:
            raise ValueError(
                f"{loc}: the deck has no [[imbalances]] to drive the response; add one"
            )
        for i, s in enumerate(ur.stations or []):
            check_station(f"{loc}.stations[{i}]", s)  # type: ignore[operator]
        names = [b.name for b in self.bearings] + [a.name for a in self.ambs]
        for i, name in enumerate(ur.forces or []):
            if name not in names:
                raise ValueError(
                    f"{loc}.forces[{i}]: no bearing or AMB named '{name}' "
                    f"(bearings and AMBs: {names or 'none'})"
                )

    def _check_transient(self, tr: TransientAnalysis, check_station: object) -> "None":
        loc = "analyses.transient"
        names = [a.name for a in self.ambs]
        dropped = names if tr.drop.ambs == "all" else tr.drop.ambs
        for i, name in enumerate(dropped):
            if name not in names:
                raise ValueError(
                    f"{loc}.drop.ambs[{i}]: no AMB named '{name}' (AMBs: {names or 'none'})"
                )
        shaft_of = {st: k for k, rng in enumerate(self.shaft_stations()) for st in rng}
        aux_shafts = {shaft_of[a.station] for a in self.aux_bearings}
        for a in self.ambs:
            if a.name in dropped and shaft_of[a.station] not in aux_shafts:
                raise ValueError(
                    f"{loc}.drop: AMB '{a.name}' (station {a.station}) loses power but its shaft "
                    f"'{self.shafts[shaft_of[a.station]].name}' has no auxiliary bearing; add "
                    "[[aux_bearings]] on it or leave the AMB out of drop.ambs"
                )
        if not self.aux_bearings and not self.bearings and len(dropped) == len(names):
            raise ValueError(f"{loc}: nothing holds the rotor after the drop; add [[aux_bearings]]")
        for i, b in enumerate(tr.blade_loss):
            check_station(f"{loc}.blade_loss[{i}].station", b.station)  # type: ignore[operator]
        for i, ld in enumerate(tr.loads):
            check_station(f"{loc}.loads[{i}].station", ld.station)  # type: ignore[operator]
        by_name = {a.name: a for a in self.ambs}
        for i, ev in enumerate(tr.amb_events):
            if ev.amb not in by_name:
                raise ValueError(f"{loc}.amb_events[{i}].amb: no AMB named '{ev.amb}'")
            if not isinstance(by_name[ev.amb].controller, AMBForceCurrent):
                raise ValueError(
                    f"{loc}.amb_events[{i}]: AMB '{ev.amb}' is not a force_current AMB; "
                    "power events of linear AMBs are given by analyses.transient.drop"
                )
