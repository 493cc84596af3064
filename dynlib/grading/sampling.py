"""Where the judge evaluates answers: unrounded random points over each symbol's whole domain.

The generator is seeded per student and question from the key's secret
(:mod:`dynlib.grading.keyed`), so no one can tune an answer to the points. Values are
never rounded. Each declared domain is covered whole, not a comfortable middle:

- ``positive`` (masses, lengths, g, stiffnesses): log-uniform over six decades,
  [1e-3, 1e3]; in the first :data:`MODERATE` groups over [0.2, 5], the range where a
  feedback message (a factor, a missing term) reads best;
- ``real`` and ``function`` (a value or time derivative of q(t)): a random sign times a
  log-uniform magnitude in [1e-3, 1e3]; moderate groups uniform in [-2, 2];
- ``angle``: uniform over [-pi, pi], and a quarter of the wide values in [-40, 40];
- ``[lo, hi]``: uniform, or log-uniform when 0 < lo and hi/lo >= 100.

Points come in :data:`GROUPS` groups of :data:`STATES`: inside a group the ``positive``
constants are fixed and the rest varies, which is what comparing equations up to a
factor of the constants needs. :func:`far_points` adds values far outside those ranges
(1e-6, 1e6, ...) for the symbolic stage, where a term too small to see at the sample
points is looked for in high precision.

>>> import random
>>> envs = sample_points({"M": "positive", "q": "angle"}, {}, random.Random(1))
>>> len(envs), len({env["M"] for env in envs}), all(1e-3 <= env["M"] <= 1e3 for env in envs)
(32, 8, True)
>>> max(env["M"] for env in envs) / min(env["M"] for env in envs) > 100
True
"""

import random
from collections.abc import Mapping
from typing import Any

from .domain import Domain

GROUPS = 8
STATES = 4
MODERATE = 2


def draw(rng: random.Random, dom: Any, wide: bool) -> float:
    """One value of a symbol with declared domain ``dom`` (see :meth:`Domain.draw`)."""
    return Domain.of(dom).draw(rng, wide)


def _state(symbols, rng, wide, env):
    for name, dom in symbols.items():
        domain = Domain.of(dom)
        if domain.is_function:
            for variable in domain.variables(name):
                env[variable] = domain.draw(rng, wide)
        elif not domain.is_constant:
            env[name] = domain.draw(rng, wide)
    return env


def _constants(symbols, rng, wide):
    return {n: Domain.of(d).draw(rng, wide) for n, d in symbols.items() if Domain.of(d).is_constant}


def sample_points(
    symbols: Mapping[str, Any],
    params: Mapping[str, float],
    rng: random.Random,
    groups: int = GROUPS,
    states: int = STATES,
) -> list[dict[str, float]]:
    """``groups * states`` environments (name -> float); ``params`` (name -> value) are fixed."""
    points = []
    for group in range(groups):
        wide = group >= MODERATE
        constants = _constants(symbols, rng, wide)
        for _ in range(states):
            points.append({**_state(symbols, rng, wide, dict(constants)), **params})
    return points


def far_points(
    symbols: Mapping[str, Any], params: Mapping[str, float], rng: random.Random, count: int = 16
) -> list[dict[str, float]]:
    """Environments with some symbols pushed far out (1e-6 or 1e6, angles up to 1e3 rad)."""
    points = []
    for _ in range(count):
        env = _state(symbols, rng, True, _constants(symbols, rng, True))
        for name in list(env):
            if rng.random() < 0.5:
                continue
            env[name] = Domain.of(symbols.get(name.rstrip("'"), "real")).far(rng, env[name])
        points.append({**env, **params})
    return points
