"""A chain of compliant joints in series: equations of motion, exact and in their Taylor (Duffing-like) form.

``n`` links in a horizontal plane (the fish swims level: no gravity), link 1 hinged to a fixed
base by joint 1, link ``i`` hinged to link ``i - 1`` by joint ``i``. Each joint is the paper's
rotational spring (:mod:`paper.joint`: the same ``r, d, K``) with its own tension ``F_i``; its
deflection ``theta_i`` is the angle of link ``i`` relative to link ``i - 1``, so the absolute
angles are ``phi_i = theta_1 + ... + theta_i``.

Choices, stated once (every figure of :mod:`paper.chain.study` uses them):

* **Links** are identical uniform rods of length ``l`` and mass ``m``, each with the paper's
  moment of inertia ``I = m l**2 / 3`` about its proximal joint (so ``m l c = 3 I / 2`` with the
  centre of mass at ``c = l / 2``, and ``I_cm = I / 4``): the mass matrix in units of ``I`` is a
  matrix of rationals (:func:`mass_matrix`; for two joints ``[[8, 5/2], [5/2, 1]]``) and ``l``
  never appears.
* **Small-angle inertia.** The mass matrix is taken at the straight chain (all ``theta = 0``).
  Neglected: the ``cos(phi_j - phi_i)`` factor of every coupling inertia ``m l c``, ``m l**2``
  (a relative change ``-(phi_j - phi_i)**2 / 2``) and the centripetal and Coriolis torques
  ``m l c sin(phi_j - phi_i) phi_j'**2`` they bring; both are cubic in the angles and rates, like
  the spring's cubic term, and are not in the Taylor model nor in the exact-torque equations
  (:func:`exact_equations`), which differ only in the torque.
* **Fluid damping** acts on each link's absolute rotation: torque ``-zeta I phi_i'`` with the
  paper's ``zeta I`` per link, i.e. ``zeta C theta'`` with ``C = T^T T`` (:func:`damping_matrix`;
  ``T`` maps ``theta`` to ``phi``).
* **Forcing**: a torque ``I Gamma(t)``, ``Gamma = Q0 sin(Omega t)``, on the distal link: its
  virtual work ``I Gamma d phi_n`` loads every joint equally (:func:`forcing_vector`, all ones).

Per unit inertia (the paper's Eq. DuffingO for one joint),

.. math::

    \\tilde M \\ddot\\theta + \\zeta C \\dot\\theta + \\tau(\\theta_i, F_i)/I = b\\,\\Gamma,

and its Taylor form (:func:`duffing_system`) replaces ``tau/I`` by ``k_i theta_i + a_i
theta_i**3`` with ``k_i = kappa(F_i)/I``, ``a_i = alpha(F_i)/I`` of :mod:`paper.joint`. One joint
gives back the paper's Duffing equation exactly (``M = [1]``, ``C = [1]``, ``b = [1]``).
:func:`taylor_system` is the library's expansion of the exact equations (``taylor=N``);
:func:`polynomial_system` is the same model written in the coefficients of any degree ``N``
(:func:`polynomial_substitutions` gives them), which the tests prove equal to it.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from volterra_sym import PolynomialODE, PolynomialSystem
from volterra_sym.errors import ModelError, VolterraError

from paper import joint


def check_positive_int(value: object, name: str, *, error: type[VolterraError] = VolterraError,
                       what: str = "a positive integer") -> int:
    """``value`` as an ``int >= 1``, or ``error`` naming ``name`` (the chain's argument checks)."""
    if isinstance(value, bool) or not hasattr(value, "__index__") or int(value.__index__()) < 1:
        raise error(f"`{name}` must be {what}; got {value!r}")
    return int(value.__index__())

__all__ = ["T", "GAMMA", "ZETA", "ROD", "angles", "tensions", "coefficient_symbols", "duffing_symbols",
           "absolute_mass_matrix", "angle_map", "mass_matrix", "damping_matrix", "forcing_vector", "exact_equations",
           "taylor_system", "polynomial_equations", "polynomial_system", "duffing_system", "polynomial_substitutions",
           "duffing_substitutions", "check_joints"]

T = sp.Symbol("t")
#: The forcing per unit inertia, ``Gamma(t) = Q0 sin(Omega t)`` (rad/s^2): the model's input.
GAMMA = sp.Function("u")(T)
#: Specific damping ``zeta = (zeta I) / I`` (1/s).
ZETA = sp.Symbol("zeta", positive=True)

#: The uniform rod, in units of its inertia ``I`` about the proximal joint: ``m l**2``, ``m l c``,
#: ``m c**2`` and the inertia ``I_cm`` about its centre of mass (``c = l/2``, ``I = m l**2 / 3``).
ROD = {"m_l2": sp.Integer(3), "m_l_c": sp.Rational(3, 2), "m_c2": sp.Rational(3, 4), "I_cm": sp.Rational(1, 4)}


def check_joints(n: object) -> int:
    """``n`` as a number of joints (a positive integer), else a ModelError naming ``n``."""
    return check_positive_int(n, "n", error=ModelError, what="a positive number of joints")


def angles(n: int) -> tuple[sp.Expr, ...]:
    """The deflections ``theta_1(t) .. theta_n(t)`` (rad), the model's outputs."""
    return tuple(sp.Function(f"theta{i + 1}")(T) for i in range(check_joints(n)))


def tensions(n: int) -> tuple[sp.Symbol, ...]:
    """The tensions ``F_1 .. F_n`` (N), positive symbols."""
    return tuple(sp.Symbol(f"F{i + 1}", positive=True) for i in range(check_joints(n)))


def coefficient_symbols(n: int, degree: int = 3) -> dict[int, tuple[sp.Symbol, ...]]:
    """``k -> (g_k1, .., g_kn)``, odd ``k <= degree``: the Taylor coefficient of ``theta_i**k`` in ``tau_i / I``.

    Degree 1 and 3 carry the paper's names, ``k_i = kappa(F_i)/I`` and ``a_i = alpha(F_i)/I``;
    higher degrees are ``g5_i``, ``g7_i``, ...
    """
    n = check_joints(n)
    names = {1: "k", 3: "a"}
    return {k: tuple(sp.Symbol(f"{names.get(k, f'g{k}_')}{i + 1}") for i in range(n)) for k in range(1, degree + 1, 2)}


def duffing_symbols(n: int) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """``(k_1..k_n), (a_1..a_n)``: the linear and cubic stiffness per unit inertia of each joint."""
    g = coefficient_symbols(n, 3)
    return g[1], g[3]


def angle_map(n: int) -> sp.Matrix:
    """``T`` with ``phi = T theta``: lower triangular ones (absolute from relative angles)."""
    n = check_joints(n)
    return sp.Matrix(n, n, lambda i, j: 1 if j <= i else 0)


def absolute_mass_matrix(n: int) -> sp.Matrix:
    """Mass matrix of the straight chain in the absolute angles ``phi``, in units of ``I``.

    The velocity of link ``j``'s centre of mass is ``sum_{i < j} l phi_i' + c phi_j'`` (all links
    collinear), so ``M_ik = sum_j m (dv_j/dphi_i')(dv_j/dphi_k') + I_cm delta_ik``.
    """
    n = check_joints(n)
    lever = sp.Matrix(n, n, lambda j, i: 1 if i < j else (sp.Rational(1, 2) if i == j else 0))  # v_j in units of l
    return ROD["m_l2"] * lever.T * lever + ROD["I_cm"] * sp.eye(n)


@lru_cache(maxsize=None)
def mass_matrix(n: int) -> sp.ImmutableMatrix:
    """``M~ = T^T M_abs T``: the mass matrix in the deflections ``theta``, in units of ``I``."""
    Tm = angle_map(n)
    return sp.ImmutableMatrix(Tm.T * absolute_mass_matrix(n) * Tm)


@lru_cache(maxsize=None)
def damping_matrix(n: int) -> sp.ImmutableMatrix:
    """``C = T^T T``: fluid damping ``zeta I phi_i'`` on every link, in the deflections, in units of ``zeta``."""
    Tm = angle_map(n)
    return sp.ImmutableMatrix(Tm.T * Tm)


@lru_cache(maxsize=None)
def forcing_vector(n: int) -> sp.ImmutableMatrix:
    """``b = T^T e_n``: a torque on the distal link loads every joint's equation equally."""
    Tm = angle_map(n)
    return sp.ImmutableMatrix(Tm.T * sp.Matrix([0] * (n - 1) + [1]))


def _linear_part(n: int) -> list[sp.Expr]:
    """``M~ theta'' + zeta C theta' - b Gamma``, one expression per joint."""
    th = sp.Matrix(angles(n))
    lin = mass_matrix(n) * th.diff(T, 2) + ZETA * damping_matrix(n) * th.diff(T) - forcing_vector(n) * GAMMA
    return list(lin)


def exact_equations(n: int) -> list[sp.Expr]:
    """The chain with the paper's exact torque (Eq. Torque) at each joint, per unit inertia, each ``= 0``.

    Symbols: ``F1..Fn``, ``epsilon, rd, K`` (:mod:`paper.joint`), ``I`` and :data:`ZETA`.
    """
    tau = joint.torque_expr()
    th, Fs = angles(n), tensions(n)
    return [lin + tau.subs({joint.THETA: th[i], joint.F: Fs[i]}) / joint.I_SYM
            for i, lin in enumerate(_linear_part(n))]


@lru_cache(maxsize=None)
def taylor_system(n: int, order: int = 3) -> PolynomialSystem | PolynomialODE:
    """The exact-torque chain expanded by the library to total degree ``order`` about rest.

    ``PolynomialSystem(exact_equations(n), ..., taylor=order)``; one joint stays a
    :class:`~volterra_sym.PolynomialODE` (``PolynomialODE(..., taylor=order)``).
    """
    eqs, th = exact_equations(n), angles(n)
    if n == 1:
        return PolynomialODE(eqs[0], th[0], GAMMA, taylor=order)
    return PolynomialSystem(eqs, th, [GAMMA], taylor=order)


def _odd_degree(degree: object) -> int:
    degree = check_positive_int(degree, "degree", error=ModelError, what="a positive odd Taylor degree")
    if degree % 2 == 0:
        raise ModelError(f"`degree` must be odd (the torque is odd in theta: its even coefficients vanish); got {degree}")
    return degree


def polynomial_equations(n: int, degree: int = 3) -> list[sp.Expr]:
    """``M~ theta'' + zeta C theta' + sum_k g_ki theta_i**k - b Gamma`` (odd ``k <= degree``), each ``= 0``."""
    th = angles(n)
    g = coefficient_symbols(n, _odd_degree(degree))
    return [lin + sp.Add(*(g[k][i] * th[i] ** k for k in g)) for i, lin in enumerate(_linear_part(n))]


@lru_cache(maxsize=None)
def polynomial_system(n: int, degree: int = 3) -> PolynomialSystem | PolynomialODE:
    """The chain with a degree-``degree`` odd polynomial torque, in the coefficients :func:`coefficient_symbols`.

    One joint stays a :class:`~volterra_sym.PolynomialODE` (``degree = 3``: the paper's Eq. DuffingO).
    """
    eqs, th = polynomial_equations(n, degree), angles(n)
    g = coefficient_symbols(n, degree)
    params = (*(s for k in g for s in g[k]), ZETA)
    if n == 1:
        return PolynomialODE(eqs[0], th[0], GAMMA, params=params)
    return PolynomialSystem(eqs, th, [GAMMA], params=params)


def duffing_system(n: int) -> PolynomialSystem | PolynomialODE:
    """The Duffing-like chain in ``k_i, a_i, zeta``: :func:`polynomial_system` of degree 3."""
    return polynomial_system(n, 3)


def polynomial_substitutions(n: int, degree: int = 3, *, geometric: bool = False) -> dict[sp.Symbol, sp.Expr]:
    """``g_ki -> c_k(F_i) / I``: the Taylor coefficients of :func:`paper.joint.taylor_coefficients` per joint.

    In ``F_i, epsilon, rd, K, I`` (the symbols of :func:`exact_equations`), or with
    ``geometric=True`` in ``F_i, r, d, K, I`` (``epsilon = d - r``, ``rd = r d``).
    """
    # a Taylor coefficient does not depend on the truncation: the paper's order-7 series (cached, computed by
    # `make paper` anyway) serves every degree up to 7
    coeffs = joint.taylor_coefficients(max(_odd_degree(degree), joint.DEFAULT_ORDER))
    geo = {joint.EPS: joint.D - joint.R, joint.RD: joint.R * joint.D} if geometric else {}
    out: dict[sp.Symbol, sp.Expr] = {}
    for k, syms in coefficient_symbols(n, degree).items():  # odd k <= degree
        per_unit = coeffs[k].subs(geo) / joint.I_SYM
        out.update({s: sp.factor(per_unit.subs(joint.F, Fi)) for s, Fi in zip(syms, tensions(n))})
    return out


def duffing_substitutions(n: int) -> dict[sp.Symbol, sp.Expr]:
    """``k_i -> kappa(F_i)/I``, ``a_i -> alpha(F_i)/I`` in ``F_i, r, d, K, I`` (as :func:`paper.joint.duffing_substitutions`)."""
    return polynomial_substitutions(n, 3, geometric=True)
