"""Deck sections of the rotor itself: shaft elements (uniform, tapered, repeated), shafts and
rigid disks (by mass properties or by geometry)."""

import math

from pydantic import Field, PrivateAttr, model_validator

from rotordrop_cli.deck.base import Int, Strict, Text
from rotordrop_cli.deck.units import (
    Inertia,
    Length,
    Mass,
)


class Element(Strict):
    """One shaft element between two stations (DyRoBeS style).

    ``od``/``id`` give the section for both stiffness and mass. Optional
    ``mass_od``/``mass_id`` give a separate mass section (laminations,
    sleeves, impellers shrunk on: mass without stiffness). A linearly
    tapered element gives ``od_left``/``od_right`` (and optionally
    ``id_left``/``id_right``) instead of ``od``/``id``. ``repeat = n`` stands
    for n identical elements in a row (n + 1 stations).
    """

    length: Length
    od: Length | None = Field(None, description="Outer diameter of the stiffness section")
    id: Length | None = Field(None, description="Inner diameter of the stiffness section (0)")
    od_left: Length | None = Field(None, description="Tapered element: outer diameter at its left")
    od_right: Length | None = Field(None, description="Tapered element: outer diameter at right")
    id_left: Length | None = Field(None, description="Tapered element: inner diameter at left (0)")
    id_right: Length | None = Field(None, description="Tapered element: inner diameter at right")
    material: str
    mass_od: Length | None = Field(None, description="Outer diameter for mass (default od)")
    mass_id: Length | None = Field(None, description="Inner diameter for mass (default id)")
    mass_material: str | None = Field(None, description="Material for the mass section")
    repeat: Int = Field(1, ge=1, le=10_000, description="The element stands this many times")

    @model_validator(mode="after")
    def _check(self) -> "Element":
        if self.length <= 0:
            raise ValueError(f"length must be positive (got {self.length:g} m)")
        tapered = [
            k
            for k in ("od_left", "od_right", "id_left", "id_right")
            if getattr(self, k) is not None
        ]
        if tapered:
            if self.od is not None or self.id is not None:
                raise ValueError(
                    f"give od/id (uniform) or od_left/od_right (tapered), not both ({tapered[0]} "
                    "with od/id)"
                )
            if self.od_left is None or self.od_right is None:
                raise ValueError("a tapered element needs both od_left and od_right")
            if (self.id_left is None) != (self.id_right is None):
                raise ValueError("a tapered element gives both id_left and id_right or neither")
            if self.mass_od is not None or self.mass_id is not None:
                raise ValueError(
                    "mass_od/mass_id go with a uniform element (od/id); a tapered element's "
                    "mass follows its taper"
                )
            ends = (
                ("left", self.od_left, self.id_left or 0.0),
                ("right", self.od_right, self.id_right or 0.0),
            )
            for side, od, id_ in ends:
                if od <= 0:
                    raise ValueError(f"od_{side} must be positive (got {od:g} m)")
                if not 0 <= id_ < od:
                    raise ValueError(
                        f"id_{side} {id_:g} m must be >= 0 and smaller than od_{side} {od:g} m"
                    )
            return self
        if self.od is None:
            raise ValueError("give od (uniform element) or od_left and od_right (tapered)")
        id_ = self.id or 0.0
        if self.od <= 0:
            raise ValueError(f"od must be positive (got {self.od:g} m)")
        if not 0 <= id_ < self.od:
            raise ValueError(
                f"inner diameter {id_:g} m must be >= 0 and smaller than outer "
                f"diameter {self.od:g} m"
            )
        mod = self.mass_od if self.mass_od is not None else self.od
        mid = self.mass_id if self.mass_id is not None else id_
        if not 0 <= mid < mod:
            raise ValueError(
                f"mass inner diameter {mid:g} m must be >= 0 and smaller than mass outer "
                f"diameter {mod:g} m"
            )
        return self

    @property
    def is_tapered(self) -> bool:
        return self.od_left is not None

    @property
    def diameters(self) -> tuple[float, float, float, float]:
        """Stiffness section (od_left, od_right, id_left, id_right) [m]."""
        if self.od_left is not None and self.od_right is not None:
            return (self.od_left, self.od_right, self.id_left or 0.0, self.id_right or 0.0)
        od, id_ = float(self.od or 0.0), float(self.id or 0.0)
        return (od, od, id_, id_)

    @property
    def mass_diameters(self) -> tuple[float, float, float, float]:
        """Mass section (od_left, od_right, id_left, id_right) [m]."""
        if self.is_tapered:
            return self.diameters
        od, _, id_, _ = self.diameters
        mod = self.mass_od if self.mass_od is not None else od
        mid = self.mass_id if self.mass_id is not None else id_
        return (mod, mod, mid, mid)


class Shaft(Strict):
    """A shaft: its elements in order; ``repeat`` is expanded on load (stations follow)."""

    name: Text
    z0: Length = Field(0.0, description="Axial position of the shaft's first station")
    elements: list[Element] = Field(min_length=1)
    _origin: list[int] | None = PrivateAttr(None)

    @model_validator(mode="after")
    def _expand_repeat(self) -> "Shaft":
        if any(el.repeat > 1 for el in self.elements):
            out, origin = [], []
            for j, el in enumerate(self.elements):
                one = el.model_copy(update={"repeat": 1})
                out += [one] * el.repeat
                origin += [j] * el.repeat
            if len(out) > 100_000:
                raise ValueError(f"{len(out)} elements after repeat; a shaft has far fewer")
            object.__setattr__(self, "elements", out)
            self._origin = origin
        return self

    def written_index(self, j: int) -> int:
        """Index in the deck as written of (expanded) element ``j``."""
        return j if self._origin is None else self._origin[j]


class Disk(Strict):
    """Rigid disk or point mass at a station (point mass: Ip = It = 0).

    Give ``mass`` (with ``Ip``, ``It``) or the geometry ``od``, ``id``,
    ``width``, ``material`` of a uniform disk: m = rho pi/4 (od^2 - id^2) w,
    Ip = m (od^2 + id^2)/8, It = Ip/2 + m w^2/12.
    """

    name: Text = ""
    station: Int
    mass: Mass | None = None
    Ip: Inertia | None = Field(None, description="Polar mass moment of inertia (0)")
    It: Inertia | None = Field(
        None, description="Transverse (diametral) mass moment of inertia (0)"
    )
    od: Length | None = Field(None, description="Geometric disk: outer diameter")
    id: Length | None = Field(None, description="Geometric disk: bore (0)")
    width: Length | None = Field(None, description="Geometric disk: axial width")
    material: str | None = Field(None, description="Geometric disk: material name")

    @model_validator(mode="after")
    def _check(self) -> "Disk":
        geo = [k for k in ("od", "id", "width", "material") if getattr(self, k) is not None]
        inertial = [k for k in ("mass", "Ip", "It") if getattr(self, k) is not None]
        if geo and inertial:
            raise ValueError(
                f"give mass/Ip/It or od/id/width/material, not both ({inertial[0]} with {geo[0]})"
            )
        if geo:
            missing = [k for k in ("od", "width", "material") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"a disk given by geometry needs {', '.join(missing)}")
            assert self.od is not None and self.width is not None
            id_ = self.id or 0.0
            if self.od <= 0 or self.width <= 0:
                raise ValueError("od and width must be positive")
            if not 0 <= id_ < self.od:
                raise ValueError(f"id {id_:g} m must be >= 0 and smaller than od {self.od:g} m")
            return self
        if self.mass is None:
            raise ValueError("give mass (with Ip, It) or od, width and material")
        if self.mass < 0 or (self.Ip or 0.0) < 0 or (self.It or 0.0) < 0:
            raise ValueError("mass, Ip and It must be >= 0")
        for k in ("Ip", "It"):
            if getattr(self, k) is None:
                object.__setattr__(self, k, 0.0)
        return self

    def with_density(self, density: float) -> "None":
        """Fill mass, Ip, It of a geometric disk from the material density (frozen model)."""
        assert self.od is not None and self.width is not None
        od, id_, w = self.od, self.id or 0.0, self.width
        m = density * math.pi / 4 * (od**2 - id_**2) * w
        ip = m * (od**2 + id_**2) / 8
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "Ip", ip)
        object.__setattr__(self, "It", ip / 2 + m * w**2 / 12)
