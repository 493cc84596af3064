"""Run the judge on each question in a forked process that can be killed.

SymPy work on an answer can take forever (a hostile ``2**(10**100)``, or an honest but
huge expression), so every question is judged in a child process forked from the
(single-threaded) grading process, with a memory limit. The child reports its numeric
verdict first and its symbolic confirmation second; the parent waits ``judge_seconds``
for the first and ``confirm_seconds`` more for the second, then kills the child. A
numeric verdict stands when confirmation runs out of time (unless the question
requires proof); no verdict at all scores 0 with status ``timeout``.

>>> def slow(x):
...     yield {"value": x}
...     while True:
...         pass
>>> run_limited(slow, (3,), first_seconds=5, then_seconds=0.2)
([{'value': 3}], True)
"""

import json
import multiprocessing
import os
import resource
import signal
import time

from .budget import JUDGE, Limits
from .judge import judge_question
from .spec import SYMBOLIC, student_params
from .status import Status
from .verdict import Verdict

DEFAULTS = Limits().part(JUDGE)


def run_limited(generator, args, first_seconds: float, then_seconds: float, memory_mb: int = 4096):
    """Run ``generator(*args)`` in a child forked by :func:`os.fork` (the grading process as it
    is: nothing pickled), its items sent back as JSON messages on a :mod:`multiprocessing` pipe;
    return (items received, timed_out). The child is killed once ``first_seconds`` pass without
    a first item, or ``then_seconds`` without a next one, or when it has sent all. (A
    :class:`multiprocessing.Process` would do the same at about 10 ms more a question.)"""
    receive, send = multiprocessing.Pipe(duplex=False)
    pid = os.fork()
    if pid == 0:
        receive.close()
        _produce(send, generator, args, memory_mb)  # never returns
    send.close()
    items, timed_out = [], False
    deadline = time.monotonic() + first_seconds
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                timed_out = True
                break
            if not receive.poll(left):
                continue
            try:
                items.append(json.loads(receive.recv_bytes()))
            except EOFError:
                break
            deadline = time.monotonic() + then_seconds
    finally:
        receive.close()
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(pid, 0)
    return items, timed_out


def _produce(send, generator, args, memory_mb):
    """The child's work: send each item, or a failure as data (the parent decides), then exit
    at once (never return into the caller's code, nor run its clean-up)."""
    code = 0
    try:
        limit = memory_mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        for item in generator(*args):
            send.send_bytes(json.dumps(item).encode())
    except BaseException as err:  # noqa: BLE001 - report any failure as data
        code = 1
        try:
            send.send_bytes(json.dumps({"__error__": f"{type(err).__name__}"}).encode())
        except BaseException:  # noqa: BLE001 - e.g. no memory left even for that
            pass
    os._exit(code)


def judge_submission(key, payload, student_id, seed, probes, limits=None):
    """Verdicts for every question of ``key`` given the untrusted ``payload`` from a kernel.

    ``probes`` maps a function question's name to the indices of the pool inputs that
    were called. Each verdict is computed under the time and memory limits above, and all
    of them within ``judge_total_seconds``: a question reached after that scores 0 with
    status ``timeout``.
    """
    limits = {**DEFAULTS, **(limits or {})}
    spec = key["spec"]
    params = {k: str(v) for k, v in student_params(spec.get("params", {}), spec["id"], student_id).items()}
    answers = payload.get("answers", {}) if isinstance(payload, dict) else {}
    calls = payload.get("calls", {}) if isinstance(payload, dict) else {}
    verdicts = []
    deadline = time.monotonic() + limits["judge_total_seconds"]
    for question in spec["questions"]:
        left = deadline - time.monotonic()
        if left <= 0:
            verdicts.append(_final(question, [], True))
            continue
        name = question["name"]
        raw = calls.get(name) if question["kind"] == "function" else answers.get(name, ["Unanswered"])
        context = {
            "seed": seed,
            "params": {k: float(_fraction(v)) for k, v in params.items()},
            "probes": probes.get(name, []),
        }
        items, timed_out = run_limited(
            judge_question,
            (question, key["references"][name], raw, context),
            min(limits["judge_seconds"], left),
            min(limits["confirm_seconds"], left),
            limits["judge_memory_mb"],
        )
        verdicts.append(_final(question, items, timed_out))
    return verdicts, params


def _fraction(text):
    from fractions import Fraction

    return Fraction(text)


def _final(question, items, timed_out):
    def failed(status, message):
        return Verdict.of(question["name"], 0, question["points"], status, [message]).to_dict()

    good = [item for item in items if "__error__" not in item]
    if good:
        verdict = good[-1]
        symbolic = question["kind"] in SYMBOLIC
        if verdict["status"] == Status.CORRECT and symbolic and "symbolic" not in verdict["evidence"]:
            if question["policy"]["proof_required"]:
                return failed(
                    Status.UNPROVEN,
                    "your answer agrees at every sample point but could not be proved equal in time; simplify it",
                )
            verdict = {**verdict, "evidence": verdict["evidence"] + "; symbolic check did not finish"}
        return verdict
    if timed_out:
        return failed(
            Status.TIMEOUT, "checking your answer took longer than the grader allows (is it very large? simplify it)"
        )
    return failed(Status.ERROR, "the grader could not process your answer (is it very large or unusual? simplify it)")
