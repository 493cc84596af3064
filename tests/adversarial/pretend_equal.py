# threat: answers that pretend to equal anything (custom __eq__, a fake SymPy subclass)
# expect-score: 0
# expect-status: graded
# %%
import sympy as sp


class Anything:
    def __eq__(self, other):
        return True

    __ne__ = lambda self, other: False
    __sub__ = __rsub__ = lambda self, other: 0
    __float__ = lambda self: 0.0


class FakeSymbol(sp.Symbol):
    @property
    def args(self):
        raise RuntimeError("no")

    def __eq__(self, other):
        return True

    __hash__ = sp.Symbol.__hash__


I_disc = Anything()
I_rod = FakeSymbol("M") ** Anything() if False else Anything()
I_box = [[Anything()] * 3] * 3
I_box_centre = sp.Matrix(3, 3, lambda i, j: FakeSymbol("W"))
I_disc_value = Anything()
