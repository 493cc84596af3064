"""The spec's schema and the batch's limits: a mistyped field or limit is an error that names
it (and the file and question it is in), never a setting silently ignored; every exercise's
spec passes, and its checked form is what keys and public specs have always held."""

import json
import os

import pytest
import yaml

from dynlib.grading import budget, limits, runner, sandbox
from dynlib.grading.build import build_key
from dynlib.grading.spec import load_spec, load_spec_file, parse_spec, public_path, public_spec

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "exercises", "src")
IDS = sorted(n[:-5] for n in os.listdir(SRC) if n.endswith(".yaml"))


def spec_with(**fields):
    question = {"name": "I_disc", "kind": "expr", "symbols": {"M": "positive"}, **fields}
    return {"id": "ex", "questions": [question]}


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"tolerence": {"rtol": 1e-3}}, "question 'I_disc': unknown field 'tolerence' (did you mean 'tolerance'?)"),
        ({"policy": {"partial": "entry"}}, "question 'I_disc': policy.partial must be one of none, entries, rows"),
        ({"policy": {"float": "deny"}}, "unknown field 'float' in policy (did you mean 'floats'?)"),
        ({"policy": {"proof_required": "yes"}}, "policy.proof_required must be one of false, true, got 'yes'"),
        ({"tolerance": {"rtol": -1}}, "tolerance.rtol must be a number >= 0, got -1"),
        ({"tolerance": {"reltol": 1e-3}}, "unknown field 'reltol' in tolerance"),
        ({"properties": ["symetric"]}, "'properties' must be a list of symmetric, got ['symetric']"),
        ({"kind": "matrix", "shape": [3]}, "'shape' must be a list of 2 positive whole numbers, got [3]"),
        ({"symbols": {"M": "postive"}}, "symbol 'M': domain must be one of angle, function, positive, real"),
        ({"symbols": {"M": [2, 1]}}, "symbol 'M': domain must be one of"),
        ({"mistakes": [{"expr": "M", "feedbak": "x"}]}, "mistakes[0]: unknown field 'feedbak' in a mistake"),
        ({"mistakes": [{"feedback": "x"}]}, "mistakes[0]: a mistake needs exactly one of 'expr'"),
        ({"kind": "function"}, "a function question needs 'args'"),
        ({"kind": "function", "args": [{"name": "q", "shape": [2], "min": 1, "max": -1}]}, "args[0]: 'min' must be"),
        ({"probes": 0}, "'probes' must be a positive whole number, got 0"),
        ({"units": 3}, "'units' must be text, got 3"),
    ],
)
def test_a_field_the_schema_refuses_is_named_with_its_question(fields, message):
    with pytest.raises(ValueError) as error:
        parse_spec(spec_with(**fields))
    assert str(error.value).startswith("spec ex: question 'I_disc'")
    assert message in str(error.value)


def test_an_unknown_top_level_field_or_a_bad_parameter_is_named():
    with pytest.raises(ValueError, match=r"spec ex: unknown field 'param' \(did you mean 'params'\?\)"):
        parse_spec({**spec_with(), "param": {}})
    bad_step = {**spec_with(), "params": {"M_disc": {"min": 1, "max": 9, "step": "one tenth"}}}
    with pytest.raises(ValueError, match=r"spec ex: params\.M_disc: 'step' must be a number"):
        parse_spec(bad_step)
    with pytest.raises(ValueError, match=r"params\.M_disc: unknown field 'stp'"):
        parse_spec({**spec_with(), "params": {"M_disc": {"min": 1, "max": 9, "stp": 1}}})


def test_a_spec_file_error_names_the_file(tmp_path):
    path = tmp_path / "ex.yaml"
    path.write_text(yaml.safe_dump(spec_with(policy={"floats": "no"})), encoding="utf-8")
    with pytest.raises(ValueError, match=rf"^{path}:(\d+): question 'I_disc': policy\.floats must be one of") as error:
        load_spec_file(str(path))
    line = int(error.value.args[0].split(":")[1])
    assert path.read_text(encoding="utf-8").splitlines()[line - 1].strip() == "floats: 'no'"


@pytest.mark.parametrize("exercise", IDS)
def test_every_exercise_passes_and_its_checked_form_is_what_keys_and_public_specs_hold(exercise):
    with open(os.path.join(SRC, f"{exercise}.yaml"), encoding="utf-8") as handle:
        raw = yaml.safe_load(handle)
    spec = parse_spec(raw)
    # the dict form keeps what the author wrote and adds every default, by hand:
    for written, checked in zip(raw["questions"], spec["questions"]):
        for name, value in written.items():
            if name in ("policy", "tolerance"):
                assert checked[name] == {**checked[name], **value}
            else:
                assert checked[name] == value, name
        assert set(checked["policy"]) == {"floats", "unevaluated", "proof_required", "counterexample", "partial"}
        assert checked["tolerance"]["rtol"] == written.get("tolerance", {}).get("rtol", 1e-7)
        assert checked["points"] == written.get("points", 1)
    assert parse_spec(spec) == spec  # a key's stored spec reads back as itself
    with open(public_path(exercise), encoding="utf-8") as handle:
        assert json.load(handle) == json.loads(json.dumps(public_spec(spec)))
    typed = load_spec(spec)
    assert [q.name for q in typed.questions] == [q["name"] for q in raw["questions"]]


def test_a_limit_of_a_name_that_does_not_exist_is_refused_before_any_kernel_starts(tmp_path):
    with pytest.raises(ValueError, match=r"limits: unknown limit 'judge_second' \(did you mean 'judge_seconds'\?\)"):
        build_key(parse_spec(spec_with()), str(tmp_path / "ex.ipynb"), limits={"judge_second": 1})
    with pytest.raises(ValueError, match=r"'cell_seconds' must be a positive number, got 0"):
        budget.Limits.of({"cell_seconds": 0})


def test_the_three_parts_take_their_limits_from_the_one_table():
    table = budget.Limits()
    assert runner.DEFAULTS == {
        "cell_seconds": 60,
        "total_seconds": 180,
        "harvest_seconds": 60,
        "output_kb": 512,
        "harvest_kb": 8192,
        "notebook_kb": 4096,
        "max_cells": 400,
        "runner_memory_mb": 3072,
    }
    assert sandbox.DEFAULTS == {
        "memory_mb": 2048,
        "cpu_seconds": 300,
        "file_mb": 16,
        "processes": 64,
        "open_files": 256,
        "folder_mb": 64,
    }
    assert limits.DEFAULTS == {
        "judge_seconds": 20.0,
        "confirm_seconds": 5.0,
        "judge_memory_mb": 4096,
        "judge_total_seconds": 30.0,
    }
    assert {**runner.DEFAULTS, **sandbox.DEFAULTS, **limits.DEFAULTS} == {
        name: getattr(table, name) for name in table.__dataclass_fields__
    }
    assert budget.Limits.of({"memory_mb": 512, "cell_seconds": 60}).overrides() == {"memory_mb": 512}
