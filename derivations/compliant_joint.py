"""The compliant joint of Carbajal, Bayma, Ziegler & Lang (Duffing model of Eq. DuffingO).

``theta'' + zeta theta' + k(F) theta + a(F) theta^3 = Q0 sin(Omega t)`` per unit inertia,
with ``k = kappa(F)/I`` and ``a = alpha(F)/I`` the Taylor coefficients of the exact
torque (Eq. Torque), *derived* by :mod:`volterra_sym.joint` (not typed in), and
``zeta = (zeta I)/I``, ``Q0 = (Q0 I)/I`` from the paper's Table. The public arguments
are physical: tension ``F`` (N), forcing frequency ``Omega`` (rad/s), and the Table's
values as keyword defaults (SI units).
"""

import sympy as sp

from volterra_sym import OMEGA, Q0, PolynomialODE
from volterra_sym import joint as J
from volterra_sym.balance import AMP, HarmonicBalance
from volterra_sym import Derivation

t = sp.Symbol("t")
theta, u = sp.Function("theta")(t), sp.Function("u")(t)
zeta, k, a = sp.symbols("zeta k a")

ODE = PolynomialODE(theta.diff(t, 2) + zeta * theta.diff(t) + k * theta + a * theta**3 - u, theta, u)

_duff = J.duffing_substitutions()
_NAMES = ("F", "Omega", "r", "d", "K", "I", "zeta_I", "Q0_I")
_pub = {n: sp.Symbol(n, real=True) for n in _NAMES}


def _public(expr):
    """``expr`` with every symbol replaced by the real public symbol of the same name."""
    return expr.xreplace({s: _pub[s.name] for s in expr.free_symbols if s.name in _pub})


#: internal symbols of the ODE and the forcing as expressions of the public arguments
_INTERNAL = {
    k: _public(_duff["k"]),
    a: _public(_duff["a"]),
    zeta: _pub["zeta_I"] / _pub["I"],
    Q0: _pub["Q0_I"] / _pub["I"],
    OMEGA: _pub["Omega"],
}

# single-harmonic balance, derived by volterra_sym.balance, in the public arguments
_HB = HarmonicBalance(ODE)
_A = sp.Symbol("_A", real=True)
_HB_CONTEXT = {
    "hb_coeffs": [sp.sympify(c).xreplace(_INTERNAL) for c in _HB.coefficients],
    "hb_trace": sp.sympify(_HB.trace).xreplace(_INTERNAL).xreplace({AMP: _A}),
    "hb_det": sp.sympify(_HB.determinant).xreplace(_INTERNAL).xreplace({AMP: _A}),
    "default_order": 7,
    "conv_orders": (11, 21),
    "positive": _NAMES,
    "ordered": (("r", "d"),),
}

DERIVATION = Derivation(
    name="compliant_joint",
    ode=ODE,
    params=("k", "a", "zeta"),
    orders=21,
    harmonics=(1,),
    source="J. P. Carbajal, R. Bayma, M. Ziegler, Z.-Q. Lang, 'Modeling and frequency domain analysis of "
    "nonlinear compliant joints for a passive dynamic swimmer', Eqs. Torque, Taylor, DuffingO and Table 1",
    description="Compliant joint of a robot fish: a rotational spring made of a linear spring (stiffness K, "
    "pre-tension F) between lever arms r and d, in its cubic (Duffing) Taylor approximation, forced by "
    "Gamma = Q0 sin(Omega t). Public arguments: tension F (N), Omega (rad/s), geometry r, d (m), K (N/m), "
    "inertia I (kg m^2), damping zeta_I = zeta*I (N m s) and forcing Q0_I = Q0*I (N m).",
    arguments=(
        "F",
        "Omega",
        ("r", J.TABLE.r),
        ("d", J.TABLE.d),
        ("K", J.TABLE.K),
        ("I", J.TABLE.I),
        ("zeta_I", J.TABLE.zeta_I),
        ("Q0_I", J.TABLE.Q0_I),
    ),
    substitutions={"k": _INTERNAL[k], "a": _INTERNAL[a], "zeta": _INTERNAL[zeta], "Q0": _INTERNAL[Q0]},
    argument_docs={
        "F": "Spring pre-tension F (N), the controlled input; > 0.",
        "Omega": "Forcing frequency Omega (rad/s) of Gamma = Q0 sin(Omega t); > 0.",
        "r": "Lever distance r (m) on the first body (Table: 20.24 +- 0.02 mm).",
        "d": "Lever distance d (m) on the second body, d > r (Table: 27.68 +- 0.02 mm).",
        "K": "Spring stiffness K (N/m) (Table: 81 +- 1 N/m).",
        "I": "Moment of inertia I (kg m^2) about the joint axis (Table: (3.1 +- 0.1) 1e-5).",
        "zeta_I": "Damping coefficient zeta*I (N m s) (Table: (2.2 +- 0.1) 1e-4).",
        "Q0_I": "Forcing torque amplitude Q0*I (N m) (Table: 1e-4).",
    },
    extras=(("compliant_joint.py.jinja", _HB_CONTEXT),),
)
