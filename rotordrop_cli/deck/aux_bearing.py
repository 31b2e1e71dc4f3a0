"""Deck section ``[[aux_bearings]]``: auxiliary (backup) bearings, their contact laws
(eq. 13-28), inner race, rolling-element stiffness and ratings."""

from typing import Annotated, Literal

from pydantic import Field, model_validator

from rotordrop_cli.deck.base import Int, Real, Strict, Text
from rotordrop_cli.deck.units import (
    AngularSpeed,
    Damping,
    Force,
    Inertia,
    Length,
    Stiffness,
    Torque,
    Velocity,
)


class PowerLawTerm(Strict):
    k: Real = Field(gt=0, description="Coefficient k_j in N/m^a_j (eq. 17)")
    a: Real = Field(gt=0, description="Exponent a_j")


class PowerLawContact(Strict):
    """Continuous contact force F_r = sum k_j (r - r0)^a_j (paper eq. 17)."""

    kind: Literal["power_law"] = "power_law"
    terms: list[PowerLawTerm] = Field(min_length=1, max_length=5)
    mu: Real | None = Field(
        None, ge=0, description="Friction coefficient (default: the bearing's mu)"
    )


class Layer(Strict):
    """One layer of a piecewise-linear contact curve (paper eq. 19-28)."""

    k: Stiffness = Field(description="Radial stiffness of this layer")
    until: Length | None = Field(
        None, description="Total radial motion r at which the next layer starts (omit on the last)"
    )
    mu: Real | None = Field(
        None,
        ge=0,
        description="Friction coefficient while in this layer (default: the bearing's mu)",
    )


class PiecewiseContact(Strict):
    """Multi-layer piecewise-linear contact, continuous in r (eq. 19-28 corrected)."""

    kind: Literal["piecewise"] = "piecewise"
    layers: list[Layer] = Field(min_length=1, max_length=5)

    @model_validator(mode="after")
    def _check(self) -> "PiecewiseContact":
        for j, layer in enumerate(self.layers):
            if layer.k <= 0:
                raise ValueError(f"layers[{j}].k must be positive")
            last = j == len(self.layers) - 1
            if last and layer.until is not None:
                raise ValueError(f"layers[{j}] is the last layer: remove 'until'")
            if not last and layer.until is None:
                raise ValueError(f"layers[{j}] needs 'until' (where layer {j + 1} starts)")
        ends = [layer.until for layer in self.layers[:-1]]
        if any(b <= a for a, b in zip(ends, ends[1:], strict=False)):  # type: ignore[operator]
            raise ValueError("layers out of order: each 'until' must exceed the previous one")
        return self


class RollingContact(Strict):
    """Rolling-element (Hertz) stiffness in series with a piecewise retainer: F = k d^n.

    n = 1.5 for ball bearings, 10/9 for roller bearings (Palmgren/Harris).
    """

    k: Real = Field(gt=0, description="Load-deflection constant, N/m^n")
    exponent: Real = Field(1.5, ge=1.0, le=2.0, description="n: 1.5 ball, 10/9 roller")


class InnerRace(Strict):
    """Rotating inner race of a rolling-element backup bearing (beyond DyRoBeS).

    J dw/dt = T R_r - T0 tanh(w / 1 rad/s) - c w: spun up by the friction force
    T at the shaft contact, resisted by the bearing's own drag torque.
    """

    inertia: Inertia = Field(description="Polar inertia J of the inner race and what turns with it")
    radius: Length | None = Field(None, description="Race contact radius (default contact_radius)")
    drag_torque: Torque = Field(0.0, description="Constant drag torque T0")
    drag_viscous: Real = Field(0.0, ge=0, description="Viscous drag c in N m s/rad")

    @model_validator(mode="after")
    def _check(self) -> "InnerRace":
        if self.inertia <= 0:
            raise ValueError("race inertia must be > 0 (omit 'race' for a fixed race)")
        if self.drag_torque < 0:
            raise ValueError("drag_torque must be >= 0")
        return self


class BearingRatings(Strict):
    """Catalogue ratings of the backup bearing, used by the drop verdict."""

    static_load: Force | None = Field(None, description="Static load rating C0")
    dynamic_load: Force | None = Field(None, description="Dynamic load rating C")
    limiting_speed: AngularSpeed | None = Field(None, description="Limiting speed of the race")


class AuxBearing(Strict):
    """Auxiliary (backup) bearing with a radial clearance (paper eq. 13-28)."""

    name: Text
    station: Int
    clearance: Length = Field(description="Radial clearance r0 (deadband)")
    contact_radius: Length = Field(description="Shaft radius R at the contact (eq. 13)")
    contact: Annotated[PiecewiseContact | PowerLawContact, Field(discriminator="kind")]
    mu: Real | None = Field(
        None,
        ge=0,
        description="Friction coefficient of every contact layer that gives none (required "
        "unless each layer gives mu)",
    )
    damping: Damping = 0.0
    damping_mode: Literal["contact", "vector", "always"] = Field(
        "contact",
        description="'contact': radial dashpot on the normal force while in contact; "
        "'vector': -C (xdot, ydot) while in contact (paper eq. 15-16, DyRoBeS); "
        "'always': -C (xdot, ydot) at all times",
    )
    offset: tuple[Length, Length] = Field((0.0, 0.0), description="Housing centre offset (x, y)")
    friction_velocity: Velocity = Field(
        1e-3, gt=0, description="Slip velocity over which Coulomb friction is regularized"
    )
    race: InnerRace | None = Field(None, description="Rotating inner race (default: fixed)")
    rolling_stiffness: RollingContact | None = Field(
        None, description="Hertz stiffness of the bearing in series with the (piecewise) layers"
    )
    ratings: BearingRatings | None = None

    @model_validator(mode="after")
    def _check(self) -> "AuxBearing":
        if self.clearance <= 0:
            raise ValueError(f"clearance must be > 0 (got {self.clearance:g} m)")
        if self.contact_radius <= 0:
            raise ValueError("contact_radius must be > 0")
        if self.damping < 0:
            raise ValueError("damping must be >= 0")
        if self.rolling_stiffness is not None and not isinstance(self.contact, PiecewiseContact):
            raise ValueError("rolling_stiffness goes with a piecewise contact (the retainer)")
        self._fill_mu()
        if isinstance(self.contact, PiecewiseContact):
            first = self.contact.layers[0].until
            if first is not None and first <= self.clearance:
                raise ValueError(
                    f"contact.layers[0].until ({first:g} m) must exceed the clearance "
                    f"({self.clearance:g} m): 'until' is total radial motion"
                )
        return self

    def _fill_mu(self) -> "None":
        """Layers without mu take the bearing's mu; neither is an error (no silent 0)."""
        c = self.contact
        parts = (
            [(f"contact.layers[{j}]", layer) for j, layer in enumerate(c.layers)]
            if isinstance(c, PiecewiseContact)
            else [("contact", c)]
        )
        for loc, part in parts:
            if part.mu is None:
                if self.mu is None:
                    raise ValueError(
                        f"{loc}.mu: no friction coefficient; give mu on the aux bearing "
                        "(all layers) or on this layer (mu = 0 for frictionless)"
                    )
                object.__setattr__(part, "mu", self.mu)
