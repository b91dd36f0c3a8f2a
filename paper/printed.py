"""The paper's printed equations, all of them, transcribed exactly as printed (nothing simplified or corrected).

Each function returns sympy expressions, so that :mod:`paper.checks` and the tests can
compare them with what :mod:`paper.joint` and volterra_sym derive. Names follow the
paper's labels. The joint's formulas (``kappa``, ``alpha``, ``F_*``) are written in the
symbols of :mod:`paper.joint` (the paper's ``S = r d`` is :data:`paper.joint.RD`); the
Volterra formulas in plain symbols ``a, k, zeta, Q0``.
``H1p, H1m, H3p, H3m`` stand for ``H_1(Omega), H_1(-Omega), H_1(3 Omega), H_1(-3 Omega)``
(the paper writes ``H_1(x)`` for ``H_1(s = j x)``).
"""

from __future__ import annotations

import sympy as sp
from volterra_sym import OMEGA
from volterra_sym import Q0 as FORCING_Q0

from paper.joint import EPS, RD, F, K

__all__ = ["H1_SYMBOLS", "output_ft_orders", "output_ft", "input_spectrum", "amplitude_rule",
           "recursive_relations", "printed_kernels", "h1_printed", "kappa_printed", "alpha_printed",
           "f_star_printed", "amplitude_polynomial_printed"]

a, k, zeta, Q0 = sp.symbols("a k zeta Q0")
H1p, H1m, H3p, H3m = sp.symbols("H1p H1m H3p H3m")
#: the four H_1 values that appear in Eq. OutputFT
H1_SYMBOLS = (H1p, H1m, H3p, H3m)


def h1_printed(s: sp.Expr) -> sp.Expr:
    """Eq. H1: ``H_1(s) = 1/(s^2 + zeta s + k)``."""
    return 1 / (s**2 + zeta * s + k)


def recursive_relations(H1, H3, H5, s: tuple, a=a, orders: tuple = (3, 5, 7)) -> dict:
    """Eq. RecursiveRel for ``H_3, H_5, H_7`` (those in ``orders``) given callables for the lower kernels.

    ``s`` is a tuple of 7 arguments (symbols or numbers); ``H_n`` takes ``s[:n]``.
    With numeric callables and a numeric ``a`` the result is numeric.
    """
    s1, s2, s3, s4, s5, s6, s7 = s
    out = {}
    if 3 in orders:
        out[3] = -a * H1(s1 + s2 + s3) * H1(s1) * H1(s2) * H1(s3)
    if 5 in orders:
        out[5] = -3 * a * H1(s1 + s2 + s3 + s4 + s5) * H1(s1) * H1(s2) * H3(s3, s4, s5)
    if 7 in orders:
        out[7] = -3 * a * H1(s1 + s2 + s3 + s4 + s5 + s6 + s7) * (
            H1(s1) * H1(s2) * H5(s3, s4, s5, s6, s7) + H1(s1) * H3(s2, s3, s4) * H3(s5, s6, s7))
    return out


def printed_kernels(k_value: float, zeta_value: float, a_value: float) -> dict:
    """Numeric callables ``n -> H_n(*s)`` built only from Eq. H1 and Eq. RecursiveRel (block forms)."""

    def h1(x):
        return 1 / (x**2 + zeta_value * x + k_value)

    def h3(*x):
        return recursive_relations(h1, None, None, (*x, 0, 0, 0, 0), a_value, (3,))[3]

    def h5(*x):
        return recursive_relations(h1, h3, None, (*x, 0, 0), a_value, (5,))[5]

    def h7(*x):
        return recursive_relations(h1, h3, h5, x, a_value, (7,))[7]

    return {1: h1, 3: h3, 5: h5, 7: h7}


def input_spectrum() -> dict[int, sp.Expr]:
    """``X_0 = 0``, ``X_{+-1} = +- j Q0 pi`` as printed."""
    return {0: sp.Integer(0), 1: sp.I * Q0 * sp.pi, -1: -sp.I * Q0 * sp.pi}


def output_ft_orders() -> dict[int, sp.Expr]:
    """Eq. OutputFT split by order in ``Q0`` (1, 3, 5, 7): ``Y(Omega) = sum_n Y_n``."""
    pre = -sp.I * sp.pi / 64
    br7 = (2 * H3p * H3m * H1m**3 * H1p**5
           + 6 * H3p * H1m**4 * H1p**5
           + 6 * H3p**2 * H1m**3 * H1p**5
           + 3 * H3m * H1m**4 * H1p**5
           - 15 * H3p * H1m**3 * H1p**6
           + 45 * H1m**3 * H1p**7
           + 45 * H1m**4 * H1p**6
           + 18 * H1m**5 * H1p**5)
    br5 = H3p * H1m**2 * H1p**4 + 6 * H1m**2 * H1p**5 + 3 * H1m**3 * H1p**4
    return {
        7: pre * 3 * a**3 * Q0**7 * br7,
        5: pre * (-12) * a**2 * Q0**5 * br5,
        3: pre * 48 * a * Q0**3 * H1m * H1p**3,
        1: pre * (-64) * Q0 * H1p,
    }


def output_ft() -> sp.Expr:
    """Eq. OutputFT, the whole printed ``Y(Omega)``."""
    return sp.Add(*output_ft_orders().values())


def amplitude_rule(Y: complex) -> float:
    """"The amplitude ... is obtained by taking the double of the modulus of ``Y(Omega)/pi``"."""
    return 2 * abs(Y / complex(sp.pi))


# ------------------------------------------------------------------ the joint (Sec. 3)
def kappa_printed() -> sp.Expr:
    """The paper's printed ``kappa(F) = S F / epsilon`` (``S`` is ``rd = r d``)."""
    return RD * F / EPS


def alpha_printed() -> sp.Expr:
    """The paper's printed ``alpha(F) = (S F/eps) [S/(2 eps^2) (eps K/F - 1) - 1/6]``."""
    return RD * F / EPS * (RD / (2 * EPS**2) * (EPS * K / F - 1) - sp.Rational(1, 6))


def f_star_printed() -> sp.Expr:
    """The paper's printed ``F_* = eps K / (eps^2/(3 S) + 1)``."""
    return EPS * K / (EPS**2 / (3 * RD) + 1)


# -------------------------------------------------------- harmonic balance (Sec. hsDuff)
def amplitude_polynomial_printed() -> tuple[sp.Expr, sp.Symbol]:
    """The paper's Eq. Amplitude transcribed exactly as printed, and its variable ``A``.

    ``A^3 9a^2/16 + A^2 3(k - Omega^2) a/2 + A[(Omega^2 + zeta^2 - 2k) Omega^2 + k^2] - Q0^2``
    with plain symbols ``A, a, k, zeta`` and volterra_sym's ``OMEGA`` and ``Q0``. It
    equals the derived ``HarmonicBalance.squared_amplitude_polynomial`` of Duffing with
    ``A -> X``: the printed ``A`` is the *squared* amplitude of ``theta = A sin(Omega t + psi)``.
    """
    A = sp.Symbol("A")
    expr = (A**3 * sp.Rational(9, 16) * a**2 + A**2 * sp.Rational(3, 2) * (k - OMEGA**2) * a
            + A * ((OMEGA**2 + zeta**2 - 2 * k) * OMEGA**2 + k**2) - FORCING_Q0**2)
    return expr, A
