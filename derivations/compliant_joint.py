"""The compliant joint of Carbajal, Bayma, Ziegler & Lang (Duffing model of Eq. DuffingO).

``theta'' + zeta theta' + k(F) theta + a(F) theta^3 = Q0 sin(Omega t)`` per unit inertia,
with ``k = kappa(F)/I`` and ``a = alpha(F)/I`` the Taylor coefficients of the exact
torque (Eq. Torque), *derived* by :mod:`paper.joint` (not typed in), and
``zeta = (zeta I)/I``, ``Q0 = (Q0 I)/I`` from the paper's Table. The public arguments
are physical: tension ``F`` (N), forcing frequency ``Omega`` (rad/s), and the Table's
values as keyword defaults (SI units).

Two extras complete the module: ``compliant_joint.py.jinja`` (next to this file) checks
the physical arguments in every evaluator (``F > 0``, ``d > r``, ...; NaN passes
through) and sets the paper's default order and convergence orders; the library's
:func:`volterra_sym.balance.balance_extra` adds ``amplitude_hb`` and
``amplitude_hb_roots`` with the same checks. Needs the project root on the import path
(``python -m volterra_sym derive`` from there).
"""

from dataclasses import replace

import sympy as sp

from paper import joint
from volterra_sym import Derivation, PolynomialODE
from volterra_sym.balance import balance_extra

t = sp.Symbol("t")
theta, u = sp.Function("theta")(t), sp.Function("u")(t)
zeta, k, a = sp.symbols("zeta k a")

ODE = PolynomialODE(theta.diff(t, 2) + zeta * theta.diff(t) + k * theta + a * theta**3 - u, theta, u)

_duffing = joint.duffing_substitutions()
_I, _zeta_I, _Q0_I = sp.symbols("I zeta_I Q0_I", real=True)

#: the joint's own extra: argument checks, default order and convergence orders
_JOINT_EXTRA = (
    "compliant_joint.py.jinja",
    {
        "default_order": joint.DEFAULT_ORDER,
        "conv_orders": joint.CONVERGENCE_ORDERS,
        "positive": ("F", "Omega", "r", "d", "K", "I", "zeta_I", "Q0_I"),
        "ordered": (("r", "d"),),
    },
)

_BASE = Derivation(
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
        ("r", joint.TABLE.r),
        ("d", joint.TABLE.d),
        ("K", joint.TABLE.K),
        ("I", joint.TABLE.I),
        ("zeta_I", joint.TABLE.zeta_I),
        ("Q0_I", joint.TABLE.Q0_I),
    ),
    substitutions={"k": _duffing["k"], "a": _duffing["a"], "zeta": _zeta_I / _I, "Q0": _Q0_I / _I},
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
    extras=(_JOINT_EXTRA,),
)

DERIVATION = replace(_BASE, extras=(_JOINT_EXTRA, balance_extra(_BASE, check="_physical")))
