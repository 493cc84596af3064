"""The wire format: how answers travel from a student's kernel to the grader, as plain JSON.

Both sides import this module and nothing else to agree on it: the kernel's side
(:mod:`~dynlib.grading.serialize` writes trees, ``harvest`` displays them) and the grader's
(:mod:`~dynlib.grading.trees` validates and reads them, the runner picks the payload out of
the notebook's outputs). It is plain Python, importable with dynlib's base dependencies.

An answer is a *tree*: nested lists, the first item the node's tag::

    ["Sym", name]            ["Int", "12"]          ["Rat", "1", "2"]
    ["Flt", "0.25"]          ["Const", "pi" | "E" | "I"]
    ["Add", a, b, ...]       ["Mul", a, b, ...]     ["Pow", base, exp]
    ["Fn", "sin", a, ...]    ["Undef", "theta", a, ...]   (an undefined function, theta(t))
    ["Piecewise", [expr, cond], ...]    cond: ["Rel", "<" | "<=" | ">" | ">=" | "==" | "!=", a, b],
                             ["And" | "Or", cond, ...], ["Not", cond], ["Bool", "true" | "false"]
    ["Der", expr, [var, n], ...]        ["Integral", expr, [var] | [var, lo, hi], ...]
    ["Eq", lhs, rhs]         ["Mat", rows, cols, e11, e12, ...]
    ["Arr", [shape...], [x, ...]]        (floats; None stands for NaN or infinity)
    ["List", a, ...]         ["Unanswered"]         ["Err", message]

The kernel displays one output of MIME type :data:`ANSWER_MIME` holding the *payload*
(:func:`payload`): the answers by name, the results of the calls of function questions
on hidden inputs, and the notebook's ``STUDENT_ID``. The grader trusts none of it.

>>> payload({"I_disc": ["Sym", "M"]}, {}, "alice")
{'format': 1, 'answers': {'I_disc': ['Sym', 'M']}, 'calls': {}, 'student_id': 'alice'}
>>> error("x" * 300)[1] == "x" * MAX_ERROR, UNANSWERED
(True, ['Unanswered'])
"""

ANSWER_MIME = "application/vnd.dynlib.answers+json"
FORMAT = 1  # the payload's version

MAX_NODES = 50_000  # nodes in one answer (and numbers in one array)
MAX_DEPTH = 300
MAX_NAME = 64  # characters of a symbol or function name
MAX_DIGITS = 400  # digits of an integer
MAX_MATRIX = 64  # rows or columns of a matrix; branches of a Piecewise; arguments of Max, Min
MAX_FLOAT_TEXT = 40  # characters of a float's text
MAX_ERROR = 200  # characters of an Err node's message

UNANSWERED = ["Unanswered"]

# Functions of one argument, by SymPy's class name.
UNARY = (
    "sin",
    "cos",
    "tan",
    "cot",
    "sec",
    "csc",
    "asin",
    "acos",
    "atan",
    "sinh",
    "cosh",
    "tanh",
    "exp",
    "log",
    "Abs",
    "sign",
    "re",
    "im",
    "conjugate",
    "floor",
    "ceiling",
)
# Functions of more than one argument, or of a variable number: name -> (fewest, most).
SEVERAL = {"atan2": (2, 2), "Mod": (2, 2), "Heaviside": (1, 2), "Max": (1, MAX_MATRIX), "Min": (1, MAX_MATRIX)}
FUNCTIONS = (*UNARY, *SEVERAL)
# SymPy's relational classes and the operator each is written as in a Piecewise condition.
RELATIONS = {
    "StrictLessThan": "<",
    "LessThan": "<=",
    "StrictGreaterThan": ">",
    "GreaterThan": ">=",
    "Equality": "==",
    "Unequality": "!=",
}
OPERATORS = tuple(RELATIONS.values())
CONSTANTS = ("pi", "E", "I")


def error(message: str) -> list:
    """The tree of an answer that could not be written (its message cut to :data:`MAX_ERROR`)."""
    return ["Err", message[:MAX_ERROR]]


def payload(answers: dict, calls: dict, student_id: object) -> dict:
    """The document the kernel displays: ``student_id`` is kept only when it is a string."""
    return {
        "format": FORMAT,
        "answers": answers,
        "calls": calls,
        "student_id": student_id if isinstance(student_id, str) else None,
    }
