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
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym._system import PolynomialSystem
from volterra_sym._validation import check_positive_int
from volterra_sym.errors import ModelError

from paper import joint

__all__ = ["T", "GAMMA", "ZETA", "ROD", "angles", "tensions", "duffing_symbols", "absolute_mass_matrix",
           "angle_map", "mass_matrix", "damping_matrix", "forcing_vector", "exact_equations", "taylor_system",
           "duffing_equations", "duffing_system", "duffing_substitutions", "check_joints"]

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


def duffing_symbols(n: int) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """``(k_1..k_n), (a_1..a_n)``: the linear and cubic stiffness per unit inertia of each joint."""
    n = check_joints(n)
    return (tuple(sp.Symbol(f"k{i + 1}") for i in range(n)), tuple(sp.Symbol(f"a{i + 1}") for i in range(n)))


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


def duffing_equations(n: int) -> list[sp.Expr]:
    """``M~ theta'' + zeta C theta' + k_i theta_i + a_i theta_i**3 - b Gamma``, each ``= 0``."""
    th = angles(n)
    k, a = duffing_symbols(n)
    return [lin + k[i] * th[i] + a[i] * th[i] ** 3 for i, lin in enumerate(_linear_part(n))]


@lru_cache(maxsize=None)
def duffing_system(n: int) -> PolynomialSystem | PolynomialODE:
    """The Duffing-like chain in ``k_i, a_i, zeta`` (one joint: a PolynomialODE, the paper's Eq. DuffingO)."""
    eqs, th = duffing_equations(n), angles(n)
    k, a = duffing_symbols(n)
    params = (*k, *a, ZETA)
    if n == 1:
        return PolynomialODE(eqs[0], th[0], GAMMA, params=params)
    return PolynomialSystem(eqs, th, [GAMMA], params=params)


def duffing_substitutions(n: int) -> dict[sp.Symbol, sp.Expr]:
    """``k_i -> kappa(F_i)/I``, ``a_i -> alpha(F_i)/I`` in ``F_i, r, d, K, I`` (:func:`paper.joint.duffing_substitutions`)."""
    per_joint = joint.duffing_substitutions()
    k, a = duffing_symbols(n)
    out: dict[sp.Symbol, sp.Expr] = {}
    for i, Fi in enumerate(tensions(n)):
        out[k[i]] = per_joint["k"].subs(joint.F, Fi)
        out[a[i]] = per_joint["a"].subs(joint.F, Fi)
    return out
