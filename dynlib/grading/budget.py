"""What a submission may spend: every limit of a batch in one typed, checked value.

A batch's limits are set in three places' terms: the runner's (a cell's and the whole run's
time, output sizes), the kernel's box (memory, CPU, files, processes) and the judge's (time
and memory to judge one question). :class:`Limits` holds them all with their defaults, and
each part takes its own share (:meth:`Limits.part`), so a limit has one name and one
default. A limit given by a name that does not exist is an error, never ignored.

>>> Limits.of({"cell_seconds": 5}).cell_seconds, Limits().judge_seconds
(5, 20.0)
>>> Limits.of({"cell_second": 5})
Traceback (most recent call last):
...
ValueError: limits: unknown limit 'cell_second' (did you mean 'cell_seconds'?)
>>> Limits.of({"memory_mb": -1})
Traceback (most recent call last):
...
ValueError: limits: 'memory_mb' must be a positive number, got -1
"""

import difflib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace

RUN, BOX, JUDGE = "run", "box", "judge"


def _limit(default: float, part: str):
    return field(default=default, metadata={"part": part})


@dataclass(frozen=True)
class Limits:
    # the run of a notebook (:mod:`~dynlib.grading.runner`)
    cell_seconds: float = _limit(60, RUN)
    total_seconds: float = _limit(180, RUN)
    harvest_seconds: float = _limit(60, RUN)  # the last cell, which reads the answers
    output_kb: int = _limit(512, RUN)  # outputs kept per run
    harvest_kb: int = _limit(8192, RUN)  # the answers' data
    notebook_kb: int = _limit(4096, RUN)
    max_cells: int = _limit(400, RUN)
    runner_memory_mb: int = _limit(3072, RUN)
    # the kernel's box (:mod:`~dynlib.grading.sandbox`)
    memory_mb: int = _limit(2048, BOX)  # address space of the kernel
    cpu_seconds: float = _limit(300, BOX)  # CPU time of the kernel, all cells together
    file_mb: int = _limit(16, BOX)  # largest file the kernel may write
    processes: int = _limit(64, BOX)  # processes and threads of the sandbox user (root only)
    open_files: int = _limit(256, BOX)
    folder_mb: int = _limit(64, BOX)  # the kernel's folder and its /tmp, /dev/shm, /var/tmp and /run together
    # judging one question (:mod:`~dynlib.grading.limits`)
    judge_seconds: float = _limit(20.0, JUDGE)  # until the numeric verdict
    confirm_seconds: float = _limit(5.0, JUDGE)  # then, for the symbolic one
    judge_memory_mb: int = _limit(4096, JUDGE)
    # all questions of one submission together: the batch judges in its own loop, so a submission
    # whose every answer is slow to judge (unevaluated integrals) must not hold the whole class
    judge_total_seconds: float = _limit(30.0, JUDGE)

    @classmethod
    def of(cls, raw: "Mapping[str, float] | Limits | None") -> "Limits":
        """The limits ``raw`` sets (name -> number), the defaults for the rest; ValueError naming a
        limit that does not exist or is not a positive number."""
        if isinstance(raw, Limits):
            return raw
        if raw is None:
            return cls()
        if not isinstance(raw, Mapping):
            raise ValueError(f"limits: expected a mapping of limit names to numbers, got {type(raw).__name__}")
        names = [f.name for f in fields(cls)]
        for name, value in raw.items():
            if name not in names:
                close = difflib.get_close_matches(str(name), names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else f" (known: {', '.join(names)})"
                raise ValueError(f"limits: unknown limit {name!r}{hint}")
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise ValueError(f"limits: {name!r} must be a positive number, got {value!r}")
        return replace(cls(), **raw)

    def part(self, part: str) -> dict[str, float]:
        """The limits of one part (:data:`RUN`, :data:`BOX` or :data:`JUDGE`), by name."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.metadata["part"] == part}

    def overrides(self) -> dict[str, float]:
        """The limits that differ from the defaults (what a job file carries)."""
        default = Limits()
        return {name: value for name, value in asdict(self).items() if value != getattr(default, name)}
