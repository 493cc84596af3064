"""A variant per student: which references a student's answers are judged against.

An exercise's ``params`` (:mod:`dynlib.grading.spec`) hold two kinds of per-student data,
both drawn from a public hash of the exercise id and the student id:

- numbers (``{min, max, step}``): the solution notebook computes with them as SymPy symbols,
  the key's references hold those symbols, and the judge puts in the student's values;
- choices (``{choose: [...]}``): they change the work itself (which axis, which body), so
  ``dynlib-grade build`` runs the solution once per *combination* of choices
  (:func:`combinations`) and the key stores each combination's references
  (``key["variants"]``, a list of ``{"choices": ..., "references": ...}``).

A student's *variant* is the combination of that student's choices with that student's
numbers; :func:`student_key` is the key as the judge sees it for one student (the references
of the student's combination). The build tells the solution notebook which combination it
runs through the file :func:`build_file` beside it, read by ``check.params(None)``.

>>> params = {"M": {"min": 1, "max": 2, "step": 1}, "body": {"choose": ["rod", "disc"]},
...           "axis": {"choose": ["x", "y", "z"]}}
>>> [label(c) for c in combinations(params)][:3]
['body=rod, axis=x', 'body=rod, axis=y', 'body=rod, axis=z']
>>> len(combinations(params)), combinations({})
(6, [{}])
>>> key = {"id": "ex", "spec": {"params": params}, "references": {"I": "first"},
...        "variants": [{"choices": c, "references": {"I": label(c)}} for c in combinations(params)]}
>>> student_key(key, {"body": "disc", "axis": "y"})["references"]
{'I': 'body=disc, axis=y'}
>>> student_key(key, {"body": "box", "axis": "y"})
Traceback (most recent call last):
...
ValueError: choices: the key of 'ex' has no variant body=box, axis=y (rebuild it: make exercises)
"""

import itertools
from collections.abc import Mapping

MAX_COMBINATIONS = 64  # each combination is one run of the solution notebook at build time


def choice_params(params: Mapping) -> dict[str, list[str]]:
    """name -> its list of choices, for the ``{choose: [...]}`` entries of ``params`` (spec order)."""
    return {name: list(p["choose"]) for name, p in params.items() if "choose" in p}


def combinations(params: Mapping) -> list[dict[str, str]]:
    """Every combination of the choices in ``params`` (``[{}]`` when there are none)."""
    choices = choice_params(params)
    found = [dict(zip(choices, values)) for values in itertools.product(*choices.values())]
    if len(found) > MAX_COMBINATIONS:
        raise ValueError(
            f"params: {len(found)} combinations of choices, more than {MAX_COMBINATIONS} "
            "(each is one run of the solution at build time); use fewer choices, or numbers"
        )
    return found


def label(choices: Mapping[str, str]) -> str:
    """A combination as text, ``axis=y, body=rod`` (in the spec's order); ``""`` for none."""
    return ", ".join(f"{name}={value}" for name, value in choices.items())


def student_key(key: Mapping, choices: Mapping[str, str]) -> dict:
    """The key with the references of the combination ``choices`` (a shallow copy)."""
    variants = key.get("variants")
    if not variants:
        return dict(key)
    for variant in variants:
        if variant["choices"] == dict(choices):
            return {**key, "references": variant["references"]}
    raise ValueError(
        f"choices: the key of {key.get('id')!r} has no variant {label(choices)} (rebuild it: make exercises)"
    )


def build_file(exercise_id: str) -> str:
    """The file beside the solution notebook that names the combination a build runs."""
    return f"{exercise_id}.variant.json"
