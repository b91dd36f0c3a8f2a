"""The double-well Duffing oscillator ``y'' + zeta y' + k y + a y**3 = u`` about ``+sqrt(-k/a)``.

For ``k < 0 < a`` the potential ``k y**2/2 + a y**4/4`` has two wells, at
``y0 = +-sqrt(-k/a)``, and a hump at ``y = 0`` (an unstable equilibrium: there is no
Volterra series about it). The series here is about the right well ``y0 =
+sqrt(-k/a)``: in the deviation ``x = y - y0`` the model is

    x'' + zeta x' - 2 k x + 3 a y0 x**2 + a x**3 = u,

stable iff ``zeta > 0`` (linear resonance ``sqrt(-2 k)``). The quadratic term makes
every order and the harmonics 0 and 2 contribute. The ODE is written with an internal
parameter ``y_e = sqrt(-k/a)`` (``k = -a y_e**2``) so that the coefficients stay
polynomial; the public arguments are ``Omega, k, zeta, a, Q0``.
"""

import sympy as sp

from volterra_sym import Derivation, PolynomialODE, about

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
zeta, a, y_e = sp.symbols("zeta a y_e")
k = sp.Symbol("k")  # public only: k = -a y_e**2

#: The double well with k = -a y_e**2, and the model about its right well y = y_e.
WELL = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) - a * y_e**2 * y + a * y**3 - u, y, u)

DERIVATION = Derivation(
    name="double_well",
    ode=about(WELL, y_e),
    params=("zeta", "a", "y_e"),
    orders=9,
    harmonics=(0, 1, 2, 3),
    arguments=("Omega", "k", "zeta", "a", "Q0"),
    substitutions={"y_e": sp.sqrt(-k / a)},
    source=(
        "I. Kovacic and M. J. Brennan (eds.), The Duffing Equation: Nonlinear Oscillators and "
        "their Behaviour, Wiley, 2011 (the twin-well Duffing oscillator); R. L. Harne and K. W. Wang, "
        "Smart Mater. Struct. 22, 023001, 2013 (bistable energy harvesters); kernels by harmonic probing "
        "as in S. A. Billings and J. C. Peyton Jones, Int. J. Control 52(4), 863-879, 1990"
    ),
    description=(
        "Damped double-well (bistable) Duffing oscillator with negative linear stiffness k < 0 and "
        "hardening cubic stiffness a > 0, per unit mass, expanded about its stable equilibrium "
        "y0 = +sqrt(-k/a) (the right well): the series describes the deviation x = y - y0, so the "
        "physical static value is y0 + c(0) of the series (the model's `equilibrium` is y0). The system above "
        "is written with y_e = sqrt(-k/a) (k = -a y_e**2). Domain: k < 0 < a and zeta > 0, where "
        "the well is asymptotically stable (L(s) = s**2 + zeta s - 2 k, linear resonance "
        "sqrt(-2 k)); for k/a > 0 there is no well (y_e is nan, so are the results), for zeta <= 0 "
        "no steady state. Valid for forcing that keeps the response in the well (no cross-well "
        "motion): check convergence(...) and that |x| stays well below the distance y0 to the hump."
    ),
    argument_docs={
        "k": "Linear stiffness per unit mass (rad/s)**2, negative (the hump at y = 0).",
        "zeta": "Viscous damping per unit mass (1/s), the coefficient of y'; positive.",
        "a": "Cubic stiffness per unit mass, the coefficient of y**3; positive. The wells are at +-sqrt(-k/a).",
    },
)
