"""Two coupled oscillators (as in ``two_dof``) forced on the first mass by two tones (issue 21).

``y1'' + (c1+c2) y1' - c2 y2' + (k1+k2) y1 - k2 y2 + b y1**2 + a (y1 - y2)**3 = u``,
``y2'' + c2 (y2' - y1') + k2 (y2 - y1) + a (y2 - y1)**3 = 0`` with
``u(t) = Q1 sin(Omega1 t + phi1) + Q2 sin(Omega2 t + phi2)``: the lines of both outputs
sit at the intermodulation frequencies ``m1 Omega1 + m2 Omega2``. Generated up to
order 7 with the lines of ``duffing_two_tone`` (the fundamentals, the second- and the
third-order products), every output at once.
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
    name="two_dof_two_tone",
    ode=SYSTEM,
    tones=2,
    orders=7,
    harmonics=(
        (1, 0), (0, 1),
        (2, 0), (0, 2), (1, 1), (1, -1), (0, 0),
        (3, 0), (0, 3), (2, 1), (2, -1), (1, 2), (-1, 2),
    ),
    arguments=("Omega1", "Omega2", "k1", "k2", "c1", "c2", "a", "b", "Q1", "Q2"),
    source=(
        "Issue 21 of volterra_sym (one codegen): the 2-DOF oscillator of issue 12 under the two-tone "
        "forcing of issue 13; multi-tone Volterra outputs as in Z. Q. Lang and S. A. Billings, "
        "Int. J. Control 78(5), 2005"
    ),
    description=(
        "Two unit masses in series: the first grounded through the spring k1 (with the quadratic "
        "stiffness b) and the damper c1 and driven by two sinusoids, the second attached to the "
        "first through the spring k2 (with the cubic stiffness a on the stretch y2 - y1) and the "
        "damper c2; the intermodulation products of the two tones are the lines m = (m1, m2) of "
        "both outputs."
    ),
    argument_docs={
        "Omega1": "Frequency (rad/s) of the first tone Q1 sin(Omega1 t + phi1), on mass 1.",
        "Omega2": "Frequency (rad/s) of the second tone Q2 sin(Omega2 t + phi2), on mass 1.",
        "Q1": "Amplitude of the first tone.",
        "Q2": "Amplitude of the second tone.",
        "k1": "Stiffness of the grounding spring of mass 1 (per unit mass).",
        "k2": "Stiffness of the coupling spring between the masses (per unit mass).",
        "c1": "Damping of mass 1 to ground (per unit mass).",
        "c2": "Damping of the coupling between the masses (per unit mass).",
        "a": "Cubic stiffness of the coupling spring, on the stretch y2 - y1.",
        "b": "Quadratic stiffness of the grounding spring, the coefficient of y1**2.",
    },
)
