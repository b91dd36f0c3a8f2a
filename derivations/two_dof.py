"""Two coupled oscillators (issue 12): unit masses, the input on the first.

``y1'' + (c1+c2) y1' - c2 y2' + (k1+k2) y1 - k2 y2 + b y1**2 + a (y1 - y2)**3 = u``,
``y2'' + c2 (y2' - y1') + k2 (y2 - y1) + a (y2 - y1)**3 = 0``: a grounded mass (spring
``k1``, damper ``c1``, quadratic spring ``b``) carrying a second mass through a
spring-damper ``k2, c2`` with a cubic coupling spring ``a``. Generated up to order 9 with
the harmonics 0..3 of both outputs.
"""

import sympy as sp

from volterra_sym import Derivation
from volterra_sym import PolynomialSystem

t = sp.Symbol("t")
y1, y2, u = (sp.Function(n)(t) for n in ("y1", "y2", "u"))
k1, k2, c1, c2, a, b = sp.symbols("k1 k2 c1 c2 a b")

SYSTEM = PolynomialSystem(
    [
        y1.diff(t, 2) + (c1 + c2) * y1.diff(t) - c2 * y2.diff(t) + (k1 + k2) * y1 - k2 * y2
        + b * y1**2 + a * (y1 - y2) ** 3 - u,
        y2.diff(t, 2) + c2 * (y2.diff(t) - y1.diff(t)) + k2 * (y2 - y1) + a * (y2 - y1) ** 3,
    ],
    [y1, y2],
    [u],
)

DERIVATION = Derivation(
    name="two_dof",
    ode=SYSTEM,
    arguments=("Omega", "k1", "k2", "c1", "c2", "a", "b", "Q0"),
    orders=9,
    harmonics=(0, 1, 2, 3),
    source="Issue 12 of volterra_sym (systems of polynomial ODEs): a 2-DOF oscillator with quadratic and cubic springs",
    description=(
        "Two unit masses in series: the first grounded through the spring k1 (with the quadratic "
        "stiffness b) and the damper c1 and driven by u, the second attached to the first through "
        "the spring k2 (with the cubic stiffness a on the stretch y2 - y1) and the damper c2."
    ),
    argument_docs={
        "k1": "Stiffness of the grounding spring of mass 1 (per unit mass).",
        "k2": "Stiffness of the coupling spring between the masses (per unit mass).",
        "c1": "Damping of mass 1 to ground (per unit mass).",
        "c2": "Damping of the coupling between the masses (per unit mass).",
        "a": "Cubic stiffness of the coupling spring, on the stretch y2 - y1.",
        "b": "Quadratic stiffness of the grounding spring, the coefficient of y1**2.",
    },
)
