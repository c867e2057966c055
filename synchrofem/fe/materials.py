"""Material protocol and the Lamé parameters used by the solid and beam forms (any object
with ``name``, ``density_kg_m3``, ``youngs_modulus_Pa``, ``poisson_ratio``; the catalog's
materials of Table 3.5 are one source: :func:`synchrofem.catalog.material`)."""

from __future__ import annotations

from typing import Protocol

from synchrofem.errors import InputError


class MaterialLike(Protocol):
    name: str
    density_kg_m3: float
    youngs_modulus_Pa: float
    poisson_ratio: float


def lame(mat: MaterialLike) -> tuple[float, float]:
    """(lambda, mu) in Pa from Young's modulus and Poisson's ratio."""
    e, nu = float(mat.youngs_modulus_Pa), float(mat.poisson_ratio)
    if not (e > 0 and -1.0 < nu < 0.5):
        raise InputError("material", f"{mat.name}: needs E > 0 and -1 < nu < 0.5, got E={e:g}, "
                         f"nu={nu:g}")
    return e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))


def shear_modulus(mat: MaterialLike) -> float:
    return lame(mat)[1]
