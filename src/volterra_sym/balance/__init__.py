"""Single-harmonic balance: equations derived with sympy, solved at many points at once.

The package is split by idea, one private module each:

``_equations``  :class:`HarmonicBalance` derives the balance equations, the amplitude
                polynomial in ``X = A^2`` and the averaged slow flow (stability) of a
                supported ODE, and evaluates them on grids.
``_roots``      vectorised real roots of real polynomials (:func:`cubic_real_roots`,
                :func:`polynomial_real_roots`) and the choice of the observed branch;
                plain numpy, shared verbatim with generated modules.
``_maxima``     :func:`line_of_maxima`: the control value maximising the amplitude at
                each frequency.
``_branches``   :func:`balance_branches`: roots on a frequency grid linked into
                continuous branches of constant stability (for drawing).
``_codegen``    :func:`balance_extra`: the extension point that adds ``amplitude_hb`` and
                ``amplitude_hb_roots`` to a derivation's generated module.
"""

from ._branches import balance_branches
from ._codegen import balance_extra
from ._equations import AMP, CHUNK, PSI, XSQ, BalanceSolution, HarmonicBalance
from ._maxima import LineOfMaxima, line_of_maxima
from ._roots import BRANCHES, cubic_real_roots, polynomial_real_roots

__all__ = [
    "AMP", "PSI", "XSQ", "BRANCHES", "CHUNK", "HarmonicBalance", "BalanceSolution", "LineOfMaxima",
    "cubic_real_roots", "polynomial_real_roots", "line_of_maxima", "balance_branches", "balance_extra",
]
