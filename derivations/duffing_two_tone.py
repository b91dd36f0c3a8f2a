"""The quadratic-cubic Duffing oscillator ``y'' + zeta y' + k y + b y**2 + a y**3 = u`` forced by two tones.

``u(t) = Q1 sin(Omega1 t + phi1) + Q2 sin(Omega2 t + phi2)``: the output lines sit at
the intermodulation frequencies ``m1 Omega1 + m2 Omega2``. Generated up to order 7 with
the fundamentals, the second-order products (``2 Omega1``, ``Omega1 +- Omega2``, the
static offset) and the third-order ones (``3 Omega1``, ``2 Omega1 - Omega2``,
``2 Omega2 - Omega1``, ...). The quadratic term makes every order contribute, so each
line collects the orders of its parity from ``|m1| + |m2|`` up.
"""

import sympy as sp

from volterra_sym import Derivation, PolynomialODE

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, a, b = sp.symbols("k zeta a b")

DERIVATION = Derivation(
    name="duffing_two_tone",
    ode=PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + b * y**2 + a * y**3 - u, y, u),
    params=("k", "zeta", "a", "b"),
    tones=2,
    orders=7,
    harmonics=(
        (1, 0), (0, 1),
        (2, 0), (0, 2), (1, 1), (1, -1), (0, 0),
        (3, 0), (0, 3), (2, 1), (2, -1), (1, 2), (-1, 2),
    ),
    arguments=("Omega1", "Omega2", "k", "zeta", "a", "b", "Q1", "Q2"),
    source=(
        "I. Kovacic and M. J. Brennan (eds.), The Duffing Equation, Wiley, 2011; multi-tone "
        "Volterra outputs and output frequencies as in Z. Q. Lang and S. A. Billings, Int. J. "
        "Control 78(5), 2005"
    ),
    description=(
        "Damped oscillator with linear stiffness k, viscous damping zeta, quadratic stiffness b "
        "(asymmetric restoring force) and cubic stiffness a, per unit mass, forced by two "
        "sinusoids; the intermodulation products of the two tones are the lines m = (m1, m2)."
    ),
    argument_docs={
        "Omega1": "Frequency (rad/s) of the first tone Q1 sin(Omega1 t + phi1).",
        "Omega2": "Frequency (rad/s) of the second tone Q2 sin(Omega2 t + phi2).",
        "Q1": "Amplitude of the first tone.",
        "Q2": "Amplitude of the second tone.",
        "k": "Linear stiffness per unit mass (rad/s)**2; the linear resonance is near sqrt(k).",
        "zeta": "Viscous damping per unit mass (1/s), the coefficient of y'.",
        "a": "Cubic stiffness per unit mass, the coefficient of y**3.",
        "b": "Quadratic stiffness per unit mass, the coefficient of y**2.",
    },
)
