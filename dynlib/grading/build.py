"""Instructor build: exercise sources -> student notebooks, public specs and grading keys.

Source layout (``exercises/src/``): ``<id>.ipynb`` with solutions, ``<id>.yaml`` its spec.

- Code cells tagged ``solution``: the lines between ``# BEGIN SOLUTION`` and
  ``# END SOLUTION`` are replaced by ``<name> = ...`` for every answer they assign (or by
  the question's ``stub`` text); markdown cells tagged ``solution`` are dropped.
- Cells tagged ``instructor`` (e.g. computing an authored mistake) are dropped.
- A cell tagged ``student-id`` becomes ``STUDENT_ID = "your-id"``.
- Student notebooks are stored without outputs; their public specs go into the package
  (``dynlib/grading/public/``), so a downloaded notebook finds its ``check`` anywhere.

The key is made by running the source notebook in the same sandbox as a submission
and reading its answers: what the solution computes *is* the reference. Each key gets a
fresh random secret (:mod:`dynlib.grading.keyed`); function questions get a pool of
:data:`POOL` hidden inputs drawn from it, unrounded, with the solution's outputs, so the
pool differs at every build and cannot be rebuilt without the key. Keys are written with
mode 0600 into a 0700 folder.

Per-student data (:mod:`dynlib.grading.variants`): the solution runs once per combination of
the spec's choices, with the numbers as SymPy symbols, and the key stores each combination's
references in ``variants`` (the first combination's also in ``references``). An ``array`` or
``function`` answer is numbers, so it can follow choices but not numbers: a build whose array
or function reference depends on a numeric param fails, naming the question and the param.
"""

import copy
import hashlib
import json
import os
import re
import tempfile
from collections.abc import Callable, Collection, Mapping
from typing import Any

import nbformat

from . import GRADER_VERSION
from .budget import Limits
from .domain import Domain
from .keyed import new_secret, pool_rng
from .runner import run
from .spec import Arg, load_spec_file, public_path, public_spec
from .status import Status
from .trees import parse, symbol_names
from .variants import build_file, combinations, label

BEGIN, END = "# BEGIN SOLUTION", "# END SOLUTION"
POOL = 256
KEY_FORMAT = 2  # 2: keys carry a secret; format 1 keys are refused by the batch


def student_source(source: str, question_names: list[str], stubs: Mapping[str, str]) -> str:
    """The student's version of a solution cell's source."""
    lines, out, inside, block = source.splitlines(), [], False, []
    for line in lines:
        stripped = line.strip()
        if stripped == BEGIN:
            inside, block = True, []
            indent = line[: len(line) - len(line.lstrip())]
        elif stripped == END:
            inside = False
            out.extend(_stub(block, question_names, stubs, indent))
        elif inside:
            block.append(line)
        else:
            out.append(line)
    if inside:
        raise ValueError(f"a solution cell has {BEGIN} without {END}")
    return "\n".join(out)


def _stub(block, names, stubs, indent):
    text = "\n".join(block)
    stub = [f"{indent}# your code here"]
    for name in names:
        if re.search(rf"^\s*(def\s+{name}\b|{name}\s*=)", text, re.MULTILINE):
            stub += [indent + s for s in stubs.get(name, f"{name} = ...").splitlines()]
    return stub


def student_notebook(nb: nbformat.NotebookNode, spec: Mapping) -> nbformat.NotebookNode:
    names = [q["name"] for q in spec["questions"]]
    stubs = {q["name"]: q["stub"] for q in spec["questions"] if "stub" in q}
    out = copy.deepcopy(nb)
    cells = []
    for cell in out.cells:
        tags = cell.metadata.get("tags", [])
        if "instructor" in tags or ("solution" in tags and cell.cell_type == "markdown"):
            continue
        if cell.cell_type == "code":
            if "solution" in tags:
                cell.source = student_source(cell.source, names, stubs)
            if "student-id" in tags:
                cell.source = 'STUDENT_ID = "your-id"  # replace with your student id, e.g. "s1234567"'
            cell.outputs, cell.execution_count = [], None
        cell.metadata.pop("execution", None)
        cell.metadata["tags"] = [t for t in tags if t not in ("solution", "student-id")]
        if not cell.metadata["tags"]:
            del cell.metadata["tags"]
        cells.append(cell)
    out.cells = cells
    return out


def probe_pool(spec: Mapping, question: Mapping, secret: str) -> list[list[list[float]]]:
    """The hidden inputs for a function question: ``pool`` (default POOL) draws, uniform over
    each argument's [min, max], from a generator seeded by the key's secret.

    >>> q = {"name": "f", "args": [{"name": "q", "shape": [2], "min": -1, "max": 1}]}
    >>> pool = probe_pool({"id": "ex"}, q, "ab" * 32)
    >>> len(pool), len(pool[0][0]), pool == probe_pool({"id": "ex"}, q, "cd" * 32)
    (256, 2, False)
    """
    rng = pool_rng(secret, spec["id"], question["name"])
    return [
        [[rng.uniform(a.low, a.high) for _ in range(a.shape[0])] for a in map(Arg.of, question["args"])]
        for _ in range(question.get("pool", POOL))
    ]


def build_key(spec: Mapping, source_path: str, limits: Mapping | None = None, secret: str | None = None) -> dict:
    """Run the solution notebook (once per combination of choices, all in one kernel) and return
    the key dict (raise ValueError if a reference fails).

    ``secret`` (hex text) is drawn fresh unless given (tests give one to compare builds)."""
    secret = secret or new_secret()
    combos = combinations(spec.get("params", {}))
    limits = Limits.of(limits).overrides()  # a limit of a name that does not exist is an error
    limits.setdefault("total_seconds", Limits().total_seconds * len(combos))
    names = [q["name"] for q in spec["questions"] if q["kind"] != "function"]
    names += [m["from"] for q in spec["questions"] for m in q["mistakes"] if "from" in m]
    functions = [q["name"] for q in spec["questions"] if q["kind"] == "function"]
    pools = {name: probe_pool(spec, q, secret) for q in spec["questions"] if (name := q["name"]) in functions}
    folder = os.path.dirname(os.path.abspath(source_path))
    with open(os.path.join(folder, f"{spec['id']}.yaml"), encoding="utf-8") as handle:
        spec_text = handle.read()
    with open(source_path, "rb") as handle:
        source_sha = hashlib.sha256(handle.read()).hexdigest()
    source = nbformat.read(source_path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        passes = os.path.join(tmp, os.path.basename(source_path))
        nbformat.write(_passes_notebook(source, spec["id"], combos, names, pools), passes)
        job = {
            "notebook": passes,
            "names": [_renamed(i, n) for i in range(len(combos)) for n in names],
            "calls": {_renamed(i, n): pool for i in range(len(combos)) for n, pool in pools.items()},
            "limits": limits,
            "files": {f"{spec['id']}.yaml": spec_text},
        }
        result = run(job)
    if result["status"] != Status.OK:
        raise ValueError(
            f"{source_path}: the solution notebook did not run ({result['status']}: {result.get('message')})"
        )
    per_pass = (len(result["cells"]) - 1) // len(combos)  # the first cell defines _dynlib_frozen
    failed = [(max(0, i - 1) // per_pass, c) for i, c in enumerate(result["cells"]) if c["status"] != Status.OK]
    if failed:
        at = label(combos[failed[0][0]])
        raise ValueError(f"{source_path}{f' ({at})' if at else ''}: solution cells failed: {[c for _, c in failed]}")
    payload = result["payload"]
    variants = []
    for i, choices in enumerate(combos):
        answers = {n: payload["answers"][_renamed(i, n)] for n in names}
        calls = {n: payload["calls"][_renamed(i, n)] for n in functions}
        where = f"{source_path} ({label(choices)})" if choices else source_path
        variants.append({"choices": choices, "references": _references(spec, where, answers, calls, pools)})
    return {
        "format": KEY_FORMAT,
        "id": spec["id"],
        "secret": secret,
        "spec": spec,
        "references": variants[0]["references"],
        "variants": variants,
        "source_dir": folder,
        "source_sha256": source_sha,
        "grader_version": GRADER_VERSION,
    }


def _renamed(index, name):
    """The name an answer of the ``index``-th combination is kept under in the build's kernel."""
    return f"_variant{index}_{name}"


# A function's outputs must be those of its own pass: a later pass may change the globals it
# reads, so each pass calls it on the pool at once and keeps a function that replays them.
_FROZEN = """def _dynlib_frozen(func, pool):
    import numpy as _np
    def key(args):
        return repr([[float(x) for x in a] for a in args])
    table = {}
    for args in pool:
        try:
            table[key(args)] = (True, _np.asarray(func(*[_np.array(a, dtype=float) for a in args]), dtype=float))
        except Exception as err:
            table[key(args)] = (False, err)
    def frozen(*args):
        ok, value = table[key(args)]
        if not ok:
            raise value
        return value
    return frozen"""


def _passes_notebook(source, exercise_id, combos, names, pools):
    """The solution's code cells once per combination, each pass starting from the combination's
    build file (:func:`dynlib.grading.variants.build_file`, read by ``check.params(None)``) with
    no answer of the pass before, and ending by keeping its answers under their renamed names
    (a function's as its outputs on the pool, computed in the pass)."""
    code = [cell.source for cell in source.cells if cell.cell_type == "code"]
    cells = [_FROZEN]
    for i, choices in enumerate(combos):
        start = (
            f"with open({build_file(exercise_id)!r}, 'w', encoding='utf-8') as _handle:\n"
            f"    _handle.write({json.dumps(choices)!r})\n"
            f"for _name in {[*names, *pools]!r}:\n"
            "    globals().pop(_name, None)"
        )
        keep = [f"{_renamed(i, n)} = {n}" for n in names]
        keep += [f"{_renamed(i, n)} = _dynlib_frozen({n}, {json.dumps(pool)})" for n, pool in pools.items()]
        cells += [start, *code, "\n".join(keep) or "pass"]
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])


def _references(spec, where, answers, calls, pools):
    """The key's references of one combination of choices, from its answers and function calls."""
    from .serialize import to_tree

    numbers = [name for name, p in spec.get("params", {}).items() if "choose" not in p]
    references = {}
    for q in spec["questions"]:
        name = q["name"]
        ref = {"mistakes": []}
        if q["kind"] == "function":
            outs = calls[name]
            if any(o[0] != "Arr" for o in outs):
                bad = next(o for o in outs if o[0] != "Arr")
                raise ValueError(f"{where}: reference function {name} failed on a probe: {bad}{_follow(numbers)}")
            ref["probes"] = [{"args": a, "out": o} for a, o in zip(pools[name], outs)]
        else:
            if answers[name][0] in ("Unanswered", "Err"):
                raise ValueError(f"{where}: reference {name} could not be read: {answers[name]}{_follow(numbers)}")
            ref["tree"] = answers[name]
            used = sorted(symbol_names(parse(answers[name])) & set(numbers))
            if q["kind"] == "array" and (used or answers[name][0] != "Arr"):
                raise ValueError(
                    f"{where}: question {name} (array): its reference depends on the numeric param "
                    f"{', '.join(used) or 'of the spec'}, which an array of numbers cannot follow; "
                    "make that param a choice, or ask for an expr"
                )
        for mistake in q["mistakes"]:
            if "from" in mistake:
                tree = answers[mistake["from"]]
            else:
                tree = to_tree(_instructor_expr(mistake["expr"], q))
            ref["mistakes"].append({"tree": tree, "feedback": mistake["feedback"], "points": mistake.get("points", 0)})
        references[name] = ref
    return references


def _follow(numbers):
    """The likely reason a numeric reference fails to be read, when the spec has numeric params."""
    if not numbers:
        return ""
    return (
        f" (the solution runs with the numeric params {', '.join(numbers)} as SymPy symbols: an array "
        "or function answer cannot follow a number; make it a choice, or ask for an expr)"
    )


def _instructor_expr(text, question):
    """Parse an authored mistake (instructor's YAML, trusted) with the question's symbols."""
    import sympy as sp

    table = {
        name: sp.Function(name) if Domain.of(dom).is_function else sp.Symbol(name)
        for name, dom in question["symbols"].items()
    }
    try:
        return sp.sympify(text, locals=table)
    except (sp.SympifyError, TypeError, SyntaxError) as err:
        raise ValueError(f"question {question['name']}: cannot read the mistake {text[:60]!r}: {err}") from None


def write_private(path: str, data: Any) -> None:
    """Write JSON with mode 0600, atomically."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, mode=0o700, exist_ok=True)
    os.chmod(folder, 0o700)
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        json.dump(data, handle, indent=1, sort_keys=True)
    os.chmod(tmp, 0o600)
    os.replace(tmp, path)


def build(
    source_dir: str,
    student_dir: str,
    key_dir: str,
    only: Collection[str] | None = None,
    with_key: bool = True,
    log: Callable[[str], Any] = print,
) -> list[str]:
    """Build every exercise in ``source_dir``; return the list of exercise ids built."""
    built = []
    for name in sorted(os.listdir(source_dir)):
        if not name.endswith(".yaml"):
            continue
        spec = load_spec_file(os.path.join(source_dir, name)).to_dict()
        if only and spec["id"] not in only:
            continue
        source = os.path.join(source_dir, f"{spec['id']}.ipynb")
        nb = nbformat.read(source, as_version=4)
        nbformat.write(student_notebook(nb, spec), os.path.join(student_dir, f"{spec['id']}.ipynb"))
        with open(public_path(spec["id"]), "w", encoding="utf-8") as handle:
            json.dump(public_spec(spec), handle, indent=1, ensure_ascii=False, sort_keys=True)
            handle.write("\n")
        log(f"student notebook: {os.path.join(student_dir, spec['id'] + '.ipynb')}")
        if with_key:
            key = build_key(spec, source)
            path = os.path.join(key_dir, f"{spec['id']}.key.json")
            write_private(path, key)
            log(f"key: {path}")
        built.append(spec["id"])
    return built


def answer_notebook(
    student_nb: nbformat.NotebookNode, answers: Mapping[str, str], student_id: str | None = None
) -> nbformat.NotebookNode:
    """A filled-in copy of a student notebook, for testing a key: ``answers`` maps an answer
    name to the code that replaces its stub (``name = ...`` line, or the whole stub of a
    function question); ``student_id`` fills the ``STUDENT_ID`` cell.

    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("# your code here\\nI_disc = ...")])
    >>> answer_notebook(nb, {"I_disc": "I_disc = M * R**2 / 2"}).cells[0].source
    '# your code here\\nI_disc = M * R**2 / 2'
    """
    nb = copy.deepcopy(student_nb)
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        if student_id is not None and cell.source.startswith("STUDENT_ID ="):
            cell.source = f"STUDENT_ID = {student_id!r}"
        for name, code in answers.items():
            pattern = rf"^{name} = \.\.\.$|^def {name}\(.*?raise NotImplementedError\([^\n]*\)$"
            cell.source = re.sub(pattern, lambda _, code=code: code, cell.source, flags=re.MULTILINE | re.DOTALL)
    return nb
