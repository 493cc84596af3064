"""A symbol's domain, decided in one place: what a spec may declare, and what each choice means.

A question declares each symbol's domain (``symbols: {M: positive, q: angle}``):

- ``positive``: a physical constant (mass, length, g); a SymPy symbol with ``positive=True``;
  constant inside a group of sample points (:mod:`~dynlib.grading.sampling`), so that an
  equation may be compared up to a factor of these constants;
- ``real``: any real number; ``angle``: a real number read as an angle (radians);
- ``function``: an undefined function of time, ``q(t)``; sampled as the values ``q``, ``q'``,
  ``q''`` (:func:`derivative_name`);
- ``[lo, hi]``: a real number in that interval.

:class:`Domain` says what a domain means for each who asks: the spec (is it one?), the
sampling (a value in it), the symbolic stage (is a value inside? which SymPy assumptions?)
and the checker (which sampling variables does a symbol stand for?).

>>> Domain.of("positive").sympy_symbol("M").is_positive, Domain.of([0, 1]).contains(2.0)
(True, False)
>>> Domain.of("function").variables("q")
('q', "q'", "q''")
>>> Domain.of("complex")
Traceback (most recent call last):
...
ValueError: domain: expected one of angle, function, positive, real or [lo, hi], got 'complex'
"""

import math
import random
from dataclasses import dataclass
from typing import Any

NAMED = ("positive", "real", "angle", "function")
WIDE = (1e-3, 1e3)  # magnitudes of wide samples
NEAR = (0.2, 5.0)  # positive values in the moderate groups, where feedback reads best
FAR = (1e-6, 1e6)  # magnitudes pushed far out, for the symbolic stage
DERIVATIVES = 3  # a function symbol q(t) stands for q, q', q''


def derivative_name(func_name: str, order: int) -> str:
    """The sampling variable that stands for the ``order``-th time derivative of a function."""
    return func_name + "'" * order


def _log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


@dataclass(frozen=True)
class Domain:
    """One of :data:`NAMED`, or ``"interval"`` with bounds ``lo`` and ``hi``."""

    name: str
    lo: float | None = None
    hi: float | None = None

    @classmethod
    def of(cls, raw: Any) -> "Domain":
        """The domain a spec writes as ``raw`` (a name or ``[lo, hi]``); ValueError if it is none."""
        if isinstance(raw, Domain):
            return raw
        if isinstance(raw, str) and raw in _NAMED:
            return _NAMED[raw]
        if (
            isinstance(raw, list | tuple)
            and len(raw) == 2
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in raw)
            and raw[0] < raw[1]
        ):
            return cls("interval", raw[0], raw[1])
        raise ValueError(f"domain: expected one of {', '.join(sorted(NAMED))} or [lo, hi], got {raw!r}")

    @property
    def is_function(self) -> bool:
        return self.name == "function"

    @property
    def is_constant(self) -> bool:
        """A physical constant: fixed inside a group of sample points, a factor an equation may carry."""
        return self.name == "positive"

    def variables(self, name: str) -> tuple[str, ...]:
        """The sampling variables symbol ``name`` stands for: itself, or a function's value and derivatives."""
        if self.is_function:
            return tuple(derivative_name(name, order) for order in range(DERIVATIVES))
        return (name,)

    def sympy_symbol(self, name: str) -> Any:
        """The SymPy symbol ``name`` with this domain's assumptions (None for a function)."""
        import sympy as sp

        if self.is_function:
            return None
        if self.name == "positive":
            return sp.Symbol(name, positive=True)
        return sp.Symbol(name, real=True)

    def contains(self, value: float) -> bool:
        if self.name == "interval":
            return self.lo <= value <= self.hi
        return value > 0 if self.name == "positive" else True

    def draw(self, rng: random.Random, wide: bool) -> float:
        """One unrounded value: over the whole domain when ``wide``, else in a moderate range."""
        if self.name == "interval":
            if self.lo > 0 and self.hi / self.lo >= 100:
                return _log_uniform(rng, self.lo, self.hi)
            return rng.uniform(self.lo, self.hi)
        if self.name == "positive":
            return _log_uniform(rng, *(WIDE if wide else NEAR))
        if self.name == "angle":
            if wide and rng.random() < 0.25:
                return rng.uniform(-40.0, 40.0)
            return rng.uniform(-math.pi, math.pi)
        if not wide:
            return rng.uniform(-2.0, 2.0)
        return rng.choice((-1.0, 1.0)) * _log_uniform(rng, *WIDE)

    def far(self, rng: random.Random, value: float) -> float:
        """A value pushed far out (1e-6 or 1e6, angles up to 1e3 rad); an interval keeps ``value``."""
        if self.name == "positive":
            return rng.choice(FAR)
        if self.name == "angle":
            return rng.uniform(-1e3, 1e3)
        if self.name == "interval":
            return value
        return rng.choice((-1.0, 1.0)) * rng.choice(FAR)

    def to_raw(self) -> str | list[float]:
        """The spec's way of writing this domain."""
        return [self.lo, self.hi] if self.name == "interval" else self.name


_NAMED = {name: Domain(name) for name in NAMED}
