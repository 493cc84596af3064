"""A chain's parameters as a Markdown table, for a chapter to display (one row per link).

>>> from dynlib.description import Link
>>> print(parameter_table(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2)])).splitlines()[2])
| 1 | R | 0 | 0 | 0.5 | 0 | 2 | (0, 0, 0) | (0, 0, 0) | 0 |
"""

import sympy as sp

from dynlib.description import SerialChain


def parameter_table(chain: SerialChain) -> str:
    """The chain's parameters as a Markdown table, one row per link, numbers to 5 significant digits.

    Columns: joint type, DH offsets ``theta, d, a, alpha``, mass, centre of mass, the diagonal
    of the tensor about the centre of mass (products of inertia are listed if any is non-zero),
    actuator inertia.

    >>> from dynlib.robots import puma560_arm
    >>> print(parameter_table(puma560_arm()).splitlines()[2])
    | 1 | R | 0 | 0.672 | 0 | pi/2 | 1 | (0, 0, 0) | (0, 0.35, 0) | 0.78403 |
    """

    def number(x):
        x = sp.sympify(x)
        return f"{float(x):.5g}" if x.is_Float else str(x)

    def vector(values):
        return "(" + ", ".join(number(sp.sympify(v)) for v in values) + ")"

    rows = [
        "| link | joint | theta | d | a | alpha | m (kg) | centre of mass (m) | I_xx, I_yy, I_zz (kg m^2) | I_a |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, link in enumerate(chain.links, start=1):
        tensor = link.inertia
        moments = vector([tensor[i, i] for i in range(3)])
        if any(tensor[i, j] != 0 for i in range(3) for j in range(3) if i != j):
            moments += " + products"
        cells = [
            str(k),
            "R" if link.revolute else "P",
            *(number(v) for v in link.dh),
            number(link.mass),
            vector(link.com),
            moments,
            number(sp.sympify(link.actuator_inertia)),
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)
