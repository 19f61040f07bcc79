"""The names and units of a run's signals, per plant: what the tables
(:meth:`motionforce.Result.to_pandas`, :meth:`~motionforce.Result.to_xarray`) and
the figures label them with.

Every unit follows from three facts of the plant: the units of its coordinates
``q``, of its inputs ``tau`` and of its multiplier ``lambda`` (docs/conventions.md).
A plant whose units are not known here (a Python plant; a URDF robot's joints,
rad or m) is labelled in generic words.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from .config import ROLLING_ROWS, rolling_base

__all__ = ["PlantUnits", "plant_units", "signal_units", "unit_of", "unit_text"]


@dataclass(frozen=True)
class PlantUnits:
    """The names and units of one plant's coordinates, inputs, tracked
    coordinates and multiplier; every unit a short SI text (``"rad"``, ``"N m"``)."""

    coordinates: tuple[str, ...]
    """The names of ``q``'s entries (``q1``, ``x``, ...)."""
    coordinate_units: tuple[str, ...]
    """The unit of each entry of ``q``."""
    tracked: tuple[str, ...]
    """The names of the tracked coordinates (``desired``, ``e``, ``s``): ``q1`` of a
    holonomic plant, the outputs ``z`` of a nonholonomic one."""
    tracked_units: tuple[str, ...]
    input_units: tuple[str, ...]
    """The unit of each entry of ``tau``."""
    lam: str
    """The unit of ``lambda``: a generalized force over the unit of ``J``."""
    h: str
    """The unit of ``h(q)`` (a holonomic constraint) or of ``J q'`` (a velocity one)."""
    holonomic: bool
    rolling: int = 0
    """The number of rolling rows at the end of ``lambda``, the wheels' forces of
    a mixed plant's base, which have no desired value (0 for every other plant)."""


def _arm(n: int, lam: str, h: str) -> PlantUnits:
    names = tuple(f"q{i + 1}" for i in range(n))
    return PlantUnits(
        names, ("rad",) * n, names[:-1], ("rad",) * (n - 1), ("N m",) * n, lam, h, True
    )


def _generic(
    n: int, m: int, constraints: int, holonomic: bool, coordinate: str, force: str
) -> PlantUnits:
    names = tuple(f"q{i + 1}" for i in range(n))
    free = n - constraints
    tracked = names[:free] if holonomic else tuple(f"z{i + 1}" for i in range(free))
    return PlantUnits(
        names,
        (coordinate,) * n,
        tracked,
        (coordinate,) * free,
        (force,) * m,
        f"{force} per unit of J",
        "of h" if holonomic else "of J q'",
        holonomic,
    )


_MRR = ("m", "m", "rad")


def plant_units(config: Any) -> PlantUnits:
    """The names and units of ``config``'s plant (a :class:`motionforce.Config`)."""
    plant = config.plant
    kind = plant.kind
    if kind == "two-link-circle":
        return _arm(2, "N/m", "m^2")
    if kind == "n-link-arm":
        circle = getattr(plant, "curve", "line") == "circle"
        return _arm(len(plant.masses), "N/m" if circle else "N", "m^2" if circle else "m")
    if kind == "trolley":
        return PlantUnits(
            ("x", "y", "theta"), _MRR, ("y", "theta"), ("m", "rad"), ("N m", "N m"), "N", "m/s",
            False,
        )  # fmt: skip
    if kind == "knife-edge":
        return PlantUnits(
            ("x", "y", "phi"), _MRR, ("x", "phi"), ("m", "rad"), ("N", "N m"), "N", "m/s", False
        )
    if kind == "rolling-disk":
        return PlantUnits(
            ("x", "y", "theta", "phi"), ("m", "m", "rad", "rad"), ("phi", "theta"), ("rad", "rad"),
            ("N m", "N m"), "N", "m/s", False,
        )  # fmt: skip
    if kind == "cart-on-rail":
        return PlantUnits(
            ("x", "y", "theta"), _MRR, ("x", "theta"), ("m", "rad"), ("N", "N", "N m"), "N", "m",
            True,
        )  # fmt: skip
    n = len(plant.q0)
    if kind == "urdf":
        surface = getattr(plant, "surface", None) or {}
        constraints = 3 if isinstance(surface, dict) and surface.get("kind") == "point" else 1
        if rolling_base(plant) and not plant.tip:
            # a robot on a wheeled base alone: the base's three rolling rows, no input on
            # the planar root's x, y, theta, outputs z (the wheels', then the other joints')
            rows = ROLLING_ROWS
            units = _generic(n, n - 3, rows, False, "rad or m", "N m or N")
            return replace(units, lam="N", h="m/s")
        if plant.tip and rolling_base(plant):
            # a mixed plant: the surface's constraints, then the base's rolling ones; no
            # input on the planar root's x, y, theta
            rows = ROLLING_ROWS
            units = _generic(n, n - 3, constraints + rows, True, "rad or m", "N m or N")
            return replace(units, lam="N", h="m", rolling=rows)
        return replace(_generic(n, n, constraints, True, "rad or m", "N m or N"), lam="N", h="m")
    holonomic = bool(getattr(plant, "holonomic", True))
    constraints = int(getattr(plant, "l", 1))
    m = n if holonomic else n - constraints
    return _generic(n, m, constraints, holonomic, "plant unit", "plant unit")


def _per(unit: str, denominator: str) -> str:
    """``unit`` divided by ``denominator`` (``"rad" / "s"``: ``"rad/s"``)."""
    if unit.endswith("/s") and denominator == "s":
        return unit[:-2] + "/s^2"
    return f"{unit}/{denominator}"


def _times_s(unit: str) -> str:
    """``unit`` times s (``"N/m"``: ``"N s/m"``)."""
    top, slash, bottom = unit.partition("/")
    return f"{top} s{slash}{bottom}"


def signal_units(config: Any) -> dict[str, tuple[str, ...]]:
    """The units of every signal of a run of ``config``, by signal name: one per
    entry, or one for all the entries (:func:`unit_of` reads either). ``V`` is in
    J for every plant: ``s^T D_W s`` is twice the kinetic energy of the velocity
    ``W s``; ``delta`` and ``delta_bar``, terms of ``V'``, in W."""
    u = plant_units(config)
    q = u.coordinate_units
    y = u.tracked_units
    return {
        "t": ("s",),
        "q": q,
        "qdot": tuple(_per(x, "s") for x in q),
        "qddot": tuple(_per(_per(x, "s"), "s") for x in q),
        "tau": u.input_units,
        "lam": (u.lam,),
        "e_lam": (u.lam,),
        "e_lam_int": (_times_s(u.lam),),
        "lam_sensed": (u.lam,),
        "desired": y,
        "e": y,
        "s": tuple(_per(x, "s") for x in y),
        "c_hat": ("as c_i",),
        "V": ("J",),
        "residual": (f"{u.h} + {u.h}/s",) if u.holonomic else (u.h,),
        "delta": ("W",),
        "nu": ("1/s",),
        "delta_bar": ("W",),
        "stiffness": ("1",),
    }


def unit_of(units: tuple[str, ...], j: int) -> str:
    """The unit of entry ``j`` of a signal whose units are ``units`` (one per
    entry, or one for all)."""
    return units[j] if len(units) > 1 else units[0]


def unit_text(units: tuple[str, ...]) -> str:
    """One text for a signal's units: the unit, or the entries' units in order
    when they differ (``"m, rad"``)."""
    distinct = tuple(dict.fromkeys(units))
    return distinct[0] if len(distinct) == 1 else ", ".join(units)
