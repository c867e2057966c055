"""Materials of Table 3.5 (SI) and the Lamé parameters used by the solid forms."""

from __future__ import annotations

from typing import Mapping, Protocol

from synchrofem.errors import InputError


class MaterialLike(Protocol):
    name: str
    density_kg_m3: float
    youngs_modulus_Pa: float
    poisson_ratio: float


def table() -> Mapping[str, object]:
    """The catalog's materials (``steel``, ``carbon``, ``molybdenum``, ``sintered brass``)."""
    from synchrofem.catalog import DATA, _read, parse_materials

    return parse_materials(_read(DATA / "materials.toml"))


def material(name: str):
    """Material by name, case-insensitive (``InputError`` naming the known ones otherwise)."""
    known = table()
    for k, v in known.items():
        if k.lower() == str(name).strip().lower():
            return v
    raise InputError("material", f"unknown material {name!r}; known: {sorted(known)}")


def lame(mat: MaterialLike) -> tuple[float, float]:
    """(lambda, mu) in Pa from Young's modulus and Poisson's ratio."""
    e, nu = float(mat.youngs_modulus_Pa), float(mat.poisson_ratio)
    if not (e > 0 and -1.0 < nu < 0.5):
        raise InputError("material", f"{mat.name}: needs E > 0 and -1 < nu < 0.5, got E={e:g}, "
                         f"nu={nu:g}")
    return e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))


def shear_modulus(mat: MaterialLike) -> float:
    return lame(mat)[1]
