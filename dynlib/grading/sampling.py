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

import math

from .trees import derivative_name

GROUPS = 8
STATES = 4
MODERATE = 2
WIDE = (1e-3, 1e3)
NEAR = (0.2, 5.0)
FAR = (1e-6, 1e6)
DERIVATIVES = 3  # a function symbol q(t) stands for q, q', q''


def _log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def draw(rng, dom, wide):
    """One value of a symbol with declared domain ``dom``."""
    if isinstance(dom, list):
        lo, hi = float(dom[0]), float(dom[1])
        if lo > 0 and hi / lo >= 100:
            return _log_uniform(rng, lo, hi)
        return rng.uniform(lo, hi)
    if dom == "positive":
        return _log_uniform(rng, *(WIDE if wide else NEAR))
    if dom == "angle":
        if wide and rng.random() < 0.25:
            return rng.uniform(-40.0, 40.0)
        return rng.uniform(-math.pi, math.pi)
    if not wide:
        return rng.uniform(-2.0, 2.0)
    return rng.choice((-1.0, 1.0)) * _log_uniform(rng, *WIDE)


def _state(symbols, rng, wide, env):
    for name, dom in symbols.items():
        if dom == "function":
            for order in range(DERIVATIVES):
                env[derivative_name(name, order)] = draw(rng, dom, wide)
        elif dom != "positive":
            env[name] = draw(rng, dom, wide)
    return env


def sample_points(symbols, params, rng, groups=GROUPS, states=STATES):
    """``groups * states`` environments (name -> float); ``params`` (name -> value) are fixed."""
    points = []
    for group in range(groups):
        wide = group >= MODERATE
        constants = {n: draw(rng, d, wide) for n, d in symbols.items() if d == "positive"}
        for _ in range(states):
            points.append({**_state(symbols, rng, wide, dict(constants)), **params})
    return points


def far_points(symbols, params, rng, count=16):
    """Environments with some symbols pushed far out (1e-6 or 1e6, angles up to 1e3 rad)."""
    points = []
    for _ in range(count):
        env = _state(symbols, rng, True, {n: draw(rng, d, True) for n, d in symbols.items() if d == "positive"})
        for name in list(env):
            if rng.random() < 0.5:
                continue
            dom = symbols.get(name.rstrip("'"), "real")
            if dom == "positive":
                env[name] = rng.choice(FAR)
            elif dom == "angle":
                env[name] = rng.uniform(-1e3, 1e3)
            elif not isinstance(dom, list):
                env[name] = rng.choice((-1.0, 1.0)) * rng.choice(FAR)
        points.append({**env, **params})
    return points
