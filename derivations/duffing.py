"""The generic Duffing oscillator ``y'' + zeta y' + k y + a y**3 = u``.

Generated up to order 15 with the harmonics 1, 3 and 5 (even harmonics and even
orders vanish: the system is odd in ``(y, u)``).
"""

import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym import Derivation

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, a = sp.symbols("k zeta a")

DERIVATION = Derivation(
    name="duffing",
    ode=PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u),
    params=("k", "zeta", "a"),
    orders=15,
    harmonics=(1, 3, 5),
    source=(
        "I. Kovacic and M. J. Brennan (eds.), The Duffing Equation: Nonlinear Oscillators and "
        "their Behaviour, Wiley, 2011; kernels by harmonic probing as in S. A. Billings and "
        "J. C. Peyton Jones, Int. J. Control 52(4), 863-879, 1990"
    ),
    description=(
        "Damped Duffing oscillator with linear stiffness k, viscous damping zeta and cubic "
        "stiffness a (hardening for a > 0, softening for a < 0), per unit mass."
    ),
    argument_docs={
        "k": "Linear stiffness per unit mass (rad/s)**2; the linear resonance is near sqrt(k).",
        "zeta": "Viscous damping per unit mass (1/s), the coefficient of y'.",
        "a": "Cubic stiffness per unit mass, the coefficient of y**3.",
    },
)
