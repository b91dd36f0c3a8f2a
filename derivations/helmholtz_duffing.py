"""The Helmholtz-Duffing oscillator ``y'' + zeta y' + k y + b y**2 + a y**3 = u``.

The quadratic term breaks the odd symmetry: every order contributes, a static
offset ``c(0)`` and the second harmonic appear at order 2.
"""

import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym import Derivation

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, b, a = sp.symbols("k zeta b a")

DERIVATION = Derivation(
    name="helmholtz_duffing",
    ode=PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + b * y**2 + a * y**3 - u, y, u),
    params=("k", "zeta", "b", "a"),
    orders=9,
    harmonics=(0, 1, 2, 3),
    source=(
        "I. Kovacic and M. J. Brennan (eds.), The Duffing Equation: Nonlinear Oscillators and "
        "their Behaviour, Wiley, 2011 (asymmetric, quadratic-cubic stiffness); kernels by harmonic "
        "probing as in S. A. Billings and J. C. Peyton Jones, Int. J. Control 52(4), 863-879, 1990"
    ),
    description=(
        "Damped oscillator with quadratic (Helmholtz) and cubic (Duffing) stiffness, per unit mass: "
        "an asymmetric potential, so the response has a static offset c(0) and even harmonics."
    ),
    argument_docs={
        "k": "Linear stiffness per unit mass (rad/s)**2.",
        "zeta": "Viscous damping per unit mass (1/s), the coefficient of y'.",
        "b": "Quadratic stiffness per unit mass, the coefficient of y**2.",
        "a": "Cubic stiffness per unit mass, the coefficient of y**3.",
    },
)
