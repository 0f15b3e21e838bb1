"""M-estimator losses (thesis 4.1.3): rho, its derivative psi, and the IRLS weight psi(r) / r.

Each loss is a frozen dataclass with a tuning constant ``c`` in units of the residual scale; the
module-level instances carry the usual constants for 95 percent asymptotic efficiency on
Gaussian data (Holland & Welsch 1977; Zhang 1997, "Parameter estimation techniques", IVC 15).
Residuals ``r`` are standardised (already divided by the scale, see :func:`mad_scale`). The
functions are vectorised over any array shape.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from posekit._core.validate import FloatArray, as_float


def _array(r: Any) -> FloatArray:
    """The residuals as float32 or float64; complex, object, string and ragged input raise a
    ``ValueError`` naming ``r``."""
    return as_float(r, "r")


@dataclass(frozen=True)
class Loss(ABC):
    """Base of the losses: ``rho(r)``, ``psi(r) = rho'(r)``, ``weight(r) = psi(r) / r``."""

    c: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.c) and self.c > 0):
            raise ValueError(f"c: expected a positive tuning constant, got {self.c!r}")

    @property
    def name(self) -> str:
        return type(self).__name__.lower()

    @abstractmethod
    def rho(self, r: Any) -> FloatArray:
        """The loss of standardised residuals r."""

    @abstractmethod
    def psi(self, r: Any) -> FloatArray:
        """Its derivative psi(r) = rho'(r)."""

    @abstractmethod
    def weight(self, r: Any) -> FloatArray:
        """The IRLS weight psi(r) / r."""

    def inlier(self, r: Any) -> Any:
        """|r| <= c: the points a redescending loss keeps (all have weight > 0 otherwise)."""
        return np.abs(_array(r)) <= self.c


@dataclass(frozen=True)
class Tukey(Loss):
    """Tukey's biweight (thesis 4.1.3, "Turkey" in the text; errata 4.1.3), c = 4.685.

    rho = c^2 / 6 [1 - (1 - (r/c)^2)^3] for |r| <= c, else c^2 / 6; weight = (1 - (r/c)^2)^2.

    Examples
    --------
    >>> float(tukey.weight(0.0)), float(tukey.weight(5.0))
    (1.0, 0.0)
    """

    c: float = 4.685

    def rho(self, r: Any) -> FloatArray:
        u2 = np.minimum((_array(r) / self.c) ** 2, 1.0)
        return self.c**2 / 6.0 * (1.0 - (1.0 - u2) ** 3)

    def psi(self, r: Any) -> FloatArray:
        a = _array(r)
        return a * self.weight(a)

    def weight(self, r: Any) -> FloatArray:
        u2 = (_array(r) / self.c) ** 2
        return np.where(u2 > 1.0, 0.0, (1.0 - u2) ** 2)  # NaN stays NaN


@dataclass(frozen=True)
class Huber(Loss):
    """Huber's loss, c = 1.345: quadratic inside |r| <= c, linear outside.

    Examples
    --------
    >>> float(huber.weight(2.69))
    0.5
    """

    c: float = 1.345

    def rho(self, r: Any) -> FloatArray:
        a = np.abs(_array(r))
        return np.where(a <= self.c, 0.5 * a * a, self.c * a - 0.5 * self.c**2)

    def psi(self, r: Any) -> FloatArray:
        a = _array(r)
        return np.clip(a, -self.c, self.c)

    def weight(self, r: Any) -> FloatArray:
        a = np.abs(_array(r))
        return np.where(a <= self.c, 1.0, self.c / np.maximum(a, self.c))


@dataclass(frozen=True)
class Cauchy(Loss):
    """Cauchy (Lorentzian) loss, c = 2.3849: rho = c^2 / 2 log(1 + (r/c)^2).

    Examples
    --------
    >>> float(cauchy.weight(2.3849))
    0.5
    """

    c: float = 2.3849

    def rho(self, r: Any) -> FloatArray:
        return 0.5 * self.c**2 * np.log1p((_array(r) / self.c) ** 2)

    def psi(self, r: Any) -> FloatArray:
        a = _array(r)
        return a * self.weight(a)

    def weight(self, r: Any) -> FloatArray:
        return 1.0 / (1.0 + (_array(r) / self.c) ** 2)


@dataclass(frozen=True)
class Welsch(Loss):
    """Welsch (Leclerc) loss, c = 2.9846: rho = c^2 / 2 [1 - exp(-(r/c)^2)].

    Examples
    --------
    >>> round(float(welsch.weight(2.9846)), 12) == round(float(np.exp(-1.0)), 12)
    True
    """

    c: float = 2.9846

    def rho(self, r: Any) -> FloatArray:
        return 0.5 * self.c**2 * -np.expm1(-((_array(r) / self.c) ** 2))

    def psi(self, r: Any) -> FloatArray:
        a = _array(r)
        return a * self.weight(a)

    def weight(self, r: Any) -> FloatArray:
        return np.exp(-((_array(r) / self.c) ** 2))


@dataclass(frozen=True)
class GemanMcClure(Loss):
    """Geman-McClure loss, c = 1 (as Open3D's GMLoss k): rho = (r^2 / 2) / (1 + (r/c)^2).

    Examples
    --------
    >>> float(geman_mcclure.weight(1.0))
    0.25
    """

    c: float = 1.0

    @property
    def name(self) -> str:
        return "geman_mcclure"

    def rho(self, r: Any) -> FloatArray:
        u2 = np.minimum((_array(r) / self.c) ** 2, 1e300)  # rho -> c^2 / 2 without inf / inf
        return 0.5 * self.c**2 * (u2 / (1.0 + u2))

    def psi(self, r: Any) -> FloatArray:
        a = _array(r)
        return a * self.weight(a)

    def weight(self, r: Any) -> FloatArray:
        return 1.0 / (1.0 + (_array(r) / self.c) ** 2) ** 2


tukey = Tukey()
"""Tukey's biweight with c = 4.685 (the loss of thesis 4.1.3)."""
huber = Huber()
"""Huber's loss with c = 1.345."""
cauchy = Cauchy()
"""The Cauchy (Lorentzian) loss with c = 2.3849."""
welsch = Welsch()
"""Welsch's loss with c = 2.9846."""
geman_mcclure = GemanMcClure()
"""The Geman-McClure loss with c = 1."""

LOSSES: dict[str, Loss] = {
    "tukey": tukey,
    "huber": huber,
    "cauchy": cauchy,
    "welsch": welsch,
    "geman_mcclure": geman_mcclure,
}


def get_loss(loss: str | Loss) -> Loss:
    """A loss by name ("tukey", "huber", "cauchy", "welsch", "geman_mcclure") or instance."""
    if isinstance(loss, Loss):
        return loss
    if isinstance(loss, str) and loss in LOSSES:
        return LOSSES[loss]
    raise ValueError(f"loss: expected one of {sorted(LOSSES)} or a Loss instance, got {loss!r}")
