"""Units of a model: the system its numbers are in, and the names of its quantities.

A model declares its system (``units = "SI" | "US" | "none"``); the package never converts, it only
names.  The helicopter is ``"US"`` (lb, ft, s, slug); a user model that does not say is ``"none"``
and every quantity prints without a unit name.

>>> u = Units("SI")
>>> u.stiffness, u.EI, u.mass_per_length, u.frequency
('N/m', 'N m^2', 'kg/m', 'rad/s')
>>> Units("US").label("mass")
' slug'
>>> Units("none").label("mass"), Units("none").stiffness
('', '')
>>> Units.of("si").system
'SI'
"""

from dataclasses import dataclass

from .errors import InvalidValueError

__all__ = ["Units", "SYSTEMS", "QUANTITIES"]

#: The quantity names, with their unit in each system.  ``"none"`` names nothing.
QUANTITIES = {
    "force": ("N", "lb"),
    "length": ("m", "ft"),
    "mass": ("kg", "slug"),
    "time": ("s", "s"),
    "frequency": ("rad/s", "rad/s"),
    "displacement": ("m", "ft"),
    "rotation": ("rad", "rad"),
    "stiffness": ("N/m", "lb/ft"),
    "rotational_stiffness": ("N m/rad", "lb ft/rad"),
    "damping": ("N s/m", "lb s/ft"),
    "EI": ("N m^2", "lb ft^2"),
    "mass_per_length": ("kg/m", "slug/ft"),
    "inertia": ("kg m^2", "slug ft^2"),
    "line_load": ("N/m", "lb/ft"),
    "receptance": ("m/N", "ft/lb"),
    "density": ("kg/m^3", "slug/ft^3"),
}

SYSTEMS = ("SI", "US", "none")


@dataclass(frozen=True)
class Units:
    """The unit system of a model and the names of its quantities.

    Attributes
    ----------
    system : {"SI", "US", "none"}
        ``"SI"``: N, m, kg, s; ``"US"``: lb, ft, slug, s (the paper's); ``"none"``: the numbers
        are consistent but their units are not declared, and no unit name is printed.
    """

    system: str = "none"

    def __post_init__(self):
        if self.system not in SYSTEMS:
            raise InvalidValueError(f"units {self.system!r}: expected one of {', '.join(map(repr, SYSTEMS))}")

    @classmethod
    def of(cls, value):
        """``Units`` from a ``Units``, ``None`` (``"none"``) or a system name, in any letter case."""
        if isinstance(value, Units):
            return value
        if value is None:
            return cls("none")
        if not isinstance(value, str):
            raise InvalidValueError(f"units {value!r}: expected a string, one of {', '.join(SYSTEMS)}")
        for name in SYSTEMS:
            if value.strip().lower() == name.lower():
                return cls(name)
        raise InvalidValueError(f"units {value!r}: expected one of {', '.join(map(repr, SYSTEMS))}")

    def name(self, quantity):
        """The unit of ``quantity`` (a key of :data:`QUANTITIES`), ``""`` under ``"none"``."""
        try:
            si, us = QUANTITIES[quantity]
        except KeyError:
            raise InvalidValueError(f"unknown quantity {quantity!r}: expected one of {', '.join(QUANTITIES)}") from None
        return {"SI": si, "US": us, "none": ""}[self.system]

    def label(self, quantity):
        """``" unit"`` to print after a value (``""`` when there is no unit name)."""
        n = self.name(quantity)
        return f" {n}" if n else ""

    def axis(self, text, quantity):
        """An axis or column title: ``"text (unit)"``, or ``"text"`` when there is no unit name."""
        n = self.name(quantity)
        return f"{text} ({n})" if n else text

    def __getattr__(self, quantity):
        if quantity.startswith("_") or quantity not in QUANTITIES:
            raise AttributeError(quantity)
        return self.name(quantity)

    def to_dict(self):
        """``{"system": ..., quantity: unit, ...}``: the ``units`` object of the JSON outputs."""
        return {"system": self.system, **{q: self.name(q) for q in QUANTITIES}}

    def __repr__(self):
        return f"Units({self.system!r})"
