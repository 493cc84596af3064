"""Per-student draws from the key's secret: sample points and hidden inputs no one can predict.

``dynlib-grade build`` stores a random secret in every key (never in the public spec or in
a student notebook). Whatever the judge draws for a student, the sample points of every
question and the hidden inputs of a function question, is seeded by
HMAC-SHA256(secret, exercise id, student id, ...). So the same student gets the same draws
on every rerun (resume, regrade), two students get different ones, and nobody without the
key can compute them, not even with the grader's own code. ``--seed N`` (the batch *salt*)
changes every student's draws at once, for a regrade on fresh points.

>>> key = {"id": "ex", "secret": "ab" * 32}
>>> student_seed(key, "alice", 0) == student_seed(key, "alice", 0)
True
>>> student_seed(key, "alice", 0) == student_seed(key, "bob", 0)
False
>>> probe_indices(key, "alice", 0, "f", pool_size=256, count=3) == probe_indices(key, "alice", 0, "f", 256, 3)
True
>>> key_secret({"id": "ex"})
Traceback (most recent call last):
...
ValueError: the key of 'ex' has no secret: it was built by an older dynlib-grade; rebuild it with `make exercises` (dynlib-grade build)
"""

import hashlib
import hmac
import random
import secrets
from collections.abc import Mapping

SECRET_BYTES = 32


def new_secret() -> str:
    """A fresh secret for a key (hex text), from the operating system's random source."""
    return secrets.token_hex(SECRET_BYTES)


def key_secret(key: Mapping) -> str:
    """The key's secret; ValueError for a key built before keys had one."""
    secret = key.get("secret")
    if not isinstance(secret, str) or len(secret) < 2 * 16:
        raise ValueError(
            f"the key of {key.get('id')!r} has no secret: it was built by an older dynlib-grade; "
            "rebuild it with `make exercises` (dynlib-grade build)"
        )
    return secret


def derive(secret: str, *parts: object) -> str:
    """HMAC-SHA256 of the parts (joined unambiguously) under ``secret``, as hex text."""
    message = "\x1f".join(str(p) for p in parts).encode("utf-8")
    return hmac.new(secret.encode("ascii"), message, hashlib.sha256).hexdigest()


def batch_salt(key: Mapping, salt: int | None) -> int:
    """The batch's salt (``--seed``, default 0), after checking that the key has a secret."""
    key_secret(key)
    return 0 if salt is None else int(salt)


def student_seed(key: Mapping, student: str, salt: int) -> str:
    """The seed of one student's sample points (the judge adds each question's name to it)."""
    return derive(key_secret(key), "points", key["id"], student, salt)


def pool_rng(secret: str, exercise_id: str, question_name: str) -> random.Random:
    """The generator of a function question's hidden input pool (at build time)."""
    return random.Random(derive(secret, "pool", exercise_id, question_name))


def probe_indices(key: Mapping, student: str, salt: int, question_name: str, pool_size: int, count: int) -> list[int]:
    """Which ``count`` inputs of the pool one student's function is called on (sorted indices)."""
    rng = random.Random(derive(key_secret(key), "probes", key["id"], student, salt, question_name))
    return sorted(rng.sample(range(pool_size), min(count, pool_size)))
