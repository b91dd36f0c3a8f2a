"""The compliant joint of Carbajal et al.: exact torque, Taylor coefficients, F_*, F_0, F_3.

The joint (paper Sec. 2-3) is a rotational spring: a linear spring of stiffness ``K``
and pre-tension ``F`` joins a point at distance ``r`` from the axis on one body to a
point at distance ``d`` on the other. With ``epsilon = d - r`` and ``rd = r d`` (the
paper calls it ``S``; here :data:`RD`, so that it is not read as the Laplace variable)
the spring length is ``l(theta) = sqrt(epsilon**2 + 4 rd sin(theta/2)**2)`` and the
restoring torque (paper Eq. Torque) is

.. math::

    \\tau(\\theta, F) = \\frac{K (l - \\epsilon) + F}{l}\\, r d \\sin\\theta .

Everything downstream of the torque is *derived* here with sympy, never typed in:
the odd Taylor coefficients ``c_1 = kappa(F)``, ``c_3 = alpha(F)``, ``c_5``, ``c_7``,
... (:func:`taylor_coefficients`), the tension ``F_*`` where ``alpha`` vanishes
(:func:`f_star_expr`), and the Duffing model ``theta'' + zeta theta' + k theta +
a theta**3 = Gamma`` per unit inertia (:func:`duffing_substitutions`). The
paper's printed formulas are transcribed verbatim in :mod:`paper.printed`, so that
:mod:`paper.checks` and the tests can compare the two.

Two derived tensions need a definition the paper does not give; both are stated
in the docstrings of :func:`f_zero` and :func:`f_three` and their sensitivity is
reported by :mod:`paper.reproduce`.

Units are SI throughout: metres, newtons, N/m, kg m^2, seconds, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache, partial
from typing import Mapping

import numpy as np
import sympy as sp

from volterra_sym import simulate_second_order
from volterra_sym.errors import ModelError, VolterraError

__all__ = [
    "JointParameters",
    "TABLE",
    "DELTA_F",
    "THETA",
    "F",
    "R",
    "D",
    "K",
    "EPS",
    "RD",
    "DEFAULT_ORDER",
    "CONVERGENCE_ORDERS",
    "torque_expr",
    "torque",
    "taylor_coefficients",
    "taylor_torque",
    "f_star_expr",
    "f_star",
    "taylor_radius",
    "duffing_substitutions",
    "f_zero",
    "theta_error",
    "f_three",
    "f_three_uncertainty",
    "exact_restoring",
    "duffing_restoring",
    "duffing_coefficients",
    "simulate_point",
]

#: Truncation order of the paper's Eq. OutputFT: the default of the generated ``amplitude``.
DEFAULT_ORDER = 7
#: Orders ``(M, N)``, ``M < N``, of the joint's convergence indicator: mean growth per order
#: from ``c_M(1)`` to ``c_N(1)`` (the generated ``convergence`` and :mod:`paper.duffing_model`).
CONVERGENCE_ORDERS = (11, 21)

#: Force-sensor resolution used for the reference error ``Delta tau = r Delta F`` (N).
DELTA_F = 0.05

THETA = sp.Symbol("theta", real=True)
F = sp.Symbol("F", positive=True)
R = sp.Symbol("r", positive=True)
D = sp.Symbol("d", positive=True)
K = sp.Symbol("K", positive=True)
EPS = sp.Symbol("epsilon", positive=True)
#: ``r d`` (m^2), the paper's ``S``
RD = sp.Symbol("rd", positive=True)
I_SYM = sp.Symbol("I", positive=True)


@dataclass(frozen=True)
class JointParameters:
    """The paper's Table of parameters, SI units, with their stated uncertainties.

    Attributes
    ----------
    r, d : float
        Lever distances (m); ``d > r``.
    K : float
        Spring stiffness (N/m).
    I : float
        Moment of inertia about the joint axis (kg m^2).
    zeta_I : float
        ``zeta * I``, the linear damping coefficient (N m s).
    Q0_I : float
        ``Q0 * I``, the forcing torque amplitude (N m).
    freq_max : float
        Upper end of the forcing frequency range ``Omega / 2 pi in (0, freq_max]`` (Hz).
    uncertainty : dict
        Standard uncertainty of each field, as printed (``Q0_I`` has none).
    """

    r: float = 20.24e-3
    d: float = 27.68e-3
    K: float = 81.0
    I: float = 3.1e-5
    zeta_I: float = 2.2e-4
    Q0_I: float = 1e-4
    freq_max: float = 3.0
    uncertainty: Mapping[str, float] = field(
        default_factory=lambda: {"r": 0.02e-3, "d": 0.02e-3, "K": 1.0, "I": 0.1e-5, "zeta_I": 0.1e-4}
    )

    def __post_init__(self) -> None:
        for name in ("r", "d", "K", "I", "zeta_I", "Q0_I", "freq_max"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise VolterraError(f"`{name}` must be a positive finite number; got {value!r}")
        if not self.d > self.r:
            raise VolterraError(f"`d` must exceed `r` (the paper's joint has d > r); got r={self.r}, d={self.d}")

    @property
    def eps(self) -> float:
        """``epsilon = d - r`` (m): the spring length at ``theta = 0``."""
        return self.d - self.r

    @property
    def rd(self) -> float:
        """``r d`` (m^2), the paper's ``S``."""
        return self.r * self.d

    @property
    def zeta(self) -> float:
        """Specific damping ``zeta`` (1/s)."""
        return self.zeta_I / self.I

    @property
    def Q0(self) -> float:
        """Specific forcing amplitude ``Q0`` (rad/s^2)."""
        return self.Q0_I / self.I

    def sample(self, n: int, rng: np.random.Generator) -> list["JointParameters"]:
        """``n`` parameter sets drawn independently, normal with the stated uncertainties."""
        out = []
        for _ in range(n):
            draws = {k: float(getattr(self, k) + rng.normal(0.0, u)) for k, u in self.uncertainty.items()}
            out.append(replace(self, **draws))
        return out


#: The parameters of the paper's Table.
TABLE = JointParameters()


# ---------------------------------------------------------------- exact torque
def torque_expr(*, geometric: bool = False) -> sp.Expr:
    """Paper Eq. Torque in the symbols ``theta, F, epsilon, rd, K``.

    With ``geometric=True``, the spring length is built from first principles,
    ``l**2 = r**2 + d**2 - 2 r d cos(theta)`` and moment arm ``r d sin(theta)/l``,
    in the symbols ``r, d`` (an independent check of the printed form).
    """
    if geometric:
        length = sp.sqrt(R**2 + D**2 - 2 * R * D * sp.cos(THETA))
        force = K * (length - (D - R)) + F
        return force * R * D * sp.sin(THETA) / length
    length = sp.sqrt(EPS**2 + 4 * RD * sp.sin(THETA / 2) ** 2)
    return (K * (length - EPS) + F) / length * RD * sp.sin(THETA)


def torque(theta: np.ndarray | float, F: np.ndarray | float, params: JointParameters = TABLE) -> np.ndarray:
    """Exact torque ``tau(theta, F)`` (N m), broadcasting over ``theta`` and ``F``."""
    theta = np.asarray(theta, dtype=float)
    F = np.asarray(F, dtype=float)
    length = np.sqrt(params.eps**2 + 4 * params.rd * np.sin(theta / 2) ** 2)
    return (params.K * (length - params.eps) + F) / length * params.rd * np.sin(theta)


# ------------------------------------------------------------------ Taylor series
@lru_cache(maxsize=None)
def taylor_coefficients(order: int = 7) -> dict[int, sp.Expr]:
    """Odd Taylor coefficients ``c_n(F)`` of the exact torque, ``n <= order``, derived by sympy.

    ``tau = sum_n c_n theta**n``; ``c_1 = kappa(F)``, ``c_3 = alpha(F)``. Each
    coefficient is affine in ``F`` and is returned factored, in ``epsilon, rd, K, F``.
    The series has radius of convergence :func:`taylor_radius` (a branch point of
    the square root at imaginary ``theta``), so truncations of any order are only
    useful well inside it.
    """
    if not isinstance(order, int) or order < 1:
        raise VolterraError(f"`order` must be a positive integer; got {order!r}")
    th = sp.Symbol("th")
    ser = sp.series(torque_expr().subs(THETA, th), th, 0, order + 1).removeO()
    ser = sp.expand(ser)
    out = {}
    for n in range(1, order + 1, 2):
        out[n] = sp.factor(sp.simplify(ser.coeff(th, n)))
    even = [sp.simplify(ser.coeff(th, n)) for n in range(0, order + 1, 2)]
    if any(e != 0 for e in even):  # the torque is odd in theta; an even term is a derivation bug
        raise ModelError(f"even Taylor coefficients of the torque are not zero (a derivation bug): {even}")
    return out


def taylor_torque(theta: np.ndarray | float, F: np.ndarray | float, order: int = 3,
                  params: JointParameters = TABLE) -> np.ndarray:
    """The Taylor truncation ``sum_{n <= order} c_n(F) theta**n`` of the torque (N m)."""
    theta = np.asarray(theta, dtype=float)
    F = np.asarray(F, dtype=float)
    out = np.zeros(np.broadcast_shapes(theta.shape, F.shape))
    for n, (slope, offset) in _affine_coefficients(order, params).items():
        out = out + (slope * F + offset) * theta**n
    return out


def _affine_coefficients(order: int, params: JointParameters) -> dict[int, tuple[float, float]]:
    """Each ``c_n(F) = slope * F + offset`` at the given geometry."""
    funcs = _affine_functions(order)
    return {n: (float(fs(params.eps, params.rd, params.K)), float(fo(params.eps, params.rd, params.K)))
            for n, (fs, fo) in funcs.items()}


@lru_cache(maxsize=None)
def _affine_functions(order: int) -> dict[int, tuple]:
    out = {}
    for n, c in taylor_coefficients(order).items():
        c = sp.expand(c)
        out[n] = tuple(sp.lambdify((EPS, RD, K), c.coeff(F, j), "math") for j in (1, 0))
    return out


def f_star_expr() -> sp.Expr:
    """``F_*``: the unique root in ``F`` of the derived ``alpha(F) = 0`` (sympy solve)."""
    roots = sp.solve(sp.Eq(taylor_coefficients(3)[3], 0), F)
    if len(roots) != 1:
        raise ModelError(f"alpha(F) = 0 should have one root in F; got {roots}")
    return sp.factor(roots[0])


def f_star(params: JointParameters = TABLE) -> float:
    """Numeric ``F_*`` (N) at the given geometry."""
    return float(f_star_expr().subs({EPS: params.eps, RD: params.rd, K: params.K}))


def taylor_radius(params: JointParameters = TABLE) -> float:
    """Radius of convergence in ``theta`` of the torque's Taylor series (rad).

    The square root ``l(theta)`` has branch points where ``eps**2 + 4 rd
    sin(theta/2)**2 = 0``, nearest at ``theta = +-2j asinh(eps / (2 sqrt(rd)))``.
    """
    return float(2 * np.arcsinh(params.eps / (2 * np.sqrt(params.rd))))


def duffing_substitutions(params_as_symbols: bool = True) -> dict[str, sp.Expr]:
    """The Duffing coefficients per unit inertia as expressions of the joint quantities.

    Returns ``{"k": kappa/I, "a": alpha/I}`` with ``kappa, alpha`` from
    :func:`taylor_coefficients`, written in ``F, r, d, K, I`` (``epsilon = d - r``,
    ``rd = r d`` substituted). ``zeta = zeta_I / I`` and ``Q0 = Q0_I / I`` follow
    from the Table's products and are left to the caller.
    """
    coeffs = taylor_coefficients(3)
    geo = {EPS: D - R, RD: R * D}
    return {
        "k": sp.factor(coeffs[1].subs(geo) / I_SYM),
        "a": sp.factor(coeffs[3].subs(geo) / I_SYM),
    }


# ------------------------------------------------------------------------ F_0
def f_zero(theta_max: float = 0.25, *, order: int = 7, norm: str = "L2", source: str = "taylor",
           params: JointParameters = TABLE) -> float:
    """``F_0``: the tension at which the nonlinear Taylor terms up to ``order`` are smallest.

    Definition (the paper only says "up to seventh order nonlinearities give a
    minimum contribution (found via optimization)"): with
    ``N(theta; F) = sum_{3 <= n <= order} c_n(F) theta**n`` the nonlinear part of
    the Taylor truncation,

    * ``norm="L2"``: ``F_0 = argmin_F  int_0^theta_max N(theta; F)**2 dtheta``.
      Every ``c_n`` is affine in ``F``, so this is a scalar linear least-squares
      problem with a closed-form minimiser (computed exactly on a Gauss-Legendre
      rule, exact for these polynomials);
    * ``norm="max"``: ``F_0 = argmin_F max_{0 <= theta <= theta_max} |N(theta; F)|``
      (bounded scalar minimisation over ``F in (0, 2 F_*)`` on a 2001-point grid).

    With ``source="exact"`` the nonlinear part is the exact ``tau - kappa theta``
    (all orders; also affine in ``F``) sampled on 4001 points of ``[0, theta_max]``
    and ``order`` is ignored. For ``source="taylor"``, ``theta_max`` (rad) should lie
    inside the Taylor radius (:func:`taylor_radius`, 0.313 rad for the Table).
    ``F_0 -> F_*`` as ``theta_max -> 0``.
    """
    if not (0 < theta_max < np.pi):
        raise VolterraError(f"`theta_max` must lie in (0, pi) rad; got {theta_max!r}")
    if not isinstance(order, int) or order < 5 or order % 2 == 0:
        raise VolterraError(f"`order` must be an odd integer >= 5; got {order!r}")
    if source == "exact":
        th = np.linspace(0.0, theta_max, 4001)
        slope_e = torque(th, 1.0, params) - torque(th, 0.0, params) - params.rd / params.eps * th
        offset_e = torque(th, 0.0, params)
        if norm == "L2":
            return float(-np.sum(slope_e * offset_e) / np.sum(slope_e**2))
        if norm == "max":
            return _minimax(lambda f: np.abs(slope_e * f + offset_e), params)
        raise VolterraError(f"`norm` must be 'L2' or 'max'; got {norm!r}")
    if source != "taylor":
        raise VolterraError(f"`source` must be 'taylor' or 'exact'; got {source!r}")
    coeffs = {n: sc for n, sc in _affine_coefficients(order, params).items() if n >= 3}
    if norm == "L2":
        x, w = np.polynomial.legendre.leggauss(order + 2)
        th = 0.5 * theta_max * (x + 1)
        w = 0.5 * theta_max * w
        slope = sum(s * th**n for n, (s, _) in coeffs.items())
        offset = sum(o * th**n for n, (_, o) in coeffs.items())
        return float(-np.sum(w * slope * offset) / np.sum(w * slope**2))
    if norm == "max":
        th = np.linspace(0.0, theta_max, 2001)
        return _minimax(lambda f: np.abs(sum((s * f + o) * th**n for n, (s, o) in coeffs.items())), params)
    raise VolterraError(f"`norm` must be 'L2' or 'max'; got {norm!r}")


def _minimax(residual, params: JointParameters) -> float:
    """``argmin_F max residual(F)`` over ``F in (0, 2 F_*)`` (bounded Brent search)."""
    from scipy.optimize import minimize_scalar

    fs = f_star(params)
    res = minimize_scalar(lambda f: float(np.max(residual(f))), bounds=(1e-6 * fs, 2 * fs),
                          method="bounded", options={"xatol": 1e-10})
    return float(res.x)


# ------------------------------------------------------------------------ F_3
def theta_error(F: np.ndarray | float, params: JointParameters = TABLE, *, delta_F: float = DELTA_F,
                order: int = 3, n_grid: int = 4001) -> np.ndarray:
    """Approximation-error angle: the smallest ``theta in (0, pi)`` with ``|tau - taylor| = r delta_F``.

    ``taylor`` is the Taylor truncation of ``order`` (3: the Duffing model). The
    first crossing is located on a uniform ``theta`` grid of ``n_grid`` points and
    refined by bisection (60 steps, to machine precision). Vectorised over ``F``;
    ``nan`` where the error never reaches the reference in ``(0, pi)``.
    """
    F = np.atleast_1d(np.asarray(F, dtype=float))
    target = params.r * delta_F
    th = np.linspace(0.0, np.pi, n_grid)[1:]

    def excess(theta: np.ndarray, f: np.ndarray) -> np.ndarray:
        return np.abs(torque(theta, f, params) - taylor_torque(theta, f, order, params)) - target

    g = excess(th[None, :], F[:, None])
    above = g >= 0
    has = above.any(axis=1)
    idx = np.where(has, above.argmax(axis=1), 1)
    lo = th[np.maximum(idx - 1, 0)]
    lo = np.where(idx == 0, 0.0, lo)
    hi = th[idx]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        up = excess(mid, F) >= 0
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
    out = np.where(has, 0.5 * (lo + hi), np.nan)
    return out


def f_three(params: JointParameters = TABLE, *, delta_F: float = DELTA_F,
            bracket: tuple[float, float] = (0.3, 0.9)) -> tuple[float, float]:
    """``F_3``: the tension (N) at the peak of :func:`theta_error`, and the peak angle (rad).

    The peak is located on a 121-point grid over ``bracket`` (N) and refined by a
    bounded Brent search (``scipy.optimize.minimize_scalar``) on the neighbouring
    grid cells. The peak is a cusp: there the error ``|tau - taylor3|`` has a
    local minimum touching the reference and the first crossing jumps outward.
    """
    from scipy.optimize import minimize_scalar

    fs = np.linspace(*bracket, 121)
    te = theta_error(fs, params, delta_F=delta_F)
    i = int(np.nanargmax(te))
    lo, hi = fs[max(i - 1, 0)], fs[min(i + 1, len(fs) - 1)]
    res = minimize_scalar(lambda f: -float(theta_error(f, params, delta_F=delta_F)[0]),
                          bounds=(lo, hi), method="bounded", options={"xatol": 1e-9})
    return float(res.x), float(-res.fun)


def _f_three_of(params: JointParameters, delta_F: float = DELTA_F) -> float:
    return f_three(params, delta_F=delta_F)[0]


def f_three_uncertainty(n: int = 200, seed: int = 0, params: JointParameters = TABLE,
                        *, delta_F: float = DELTA_F, mapper=None) -> dict[str, float]:
    """Monte Carlo spread of ``F_3`` from the Table's uncertainties of ``r, d, K``.

    (``I`` and ``zeta I`` do not enter the torque.) Returns mean, standard deviation
    and the linearised (first-order) standard deviation from central differences.
    ``mapper(fn, items) -> list`` evaluates the draws (default: in this process; e.g.
    ``lambda f, xs: volterra_sym.sweep(f, xs).results`` for parallel draws).
    """
    rng = np.random.default_rng(seed)
    draws = params.sample(n, rng)
    fn = partial(_f_three_of, delta_F=delta_F)
    values = np.array(list(mapper(fn, draws)) if mapper is not None else [fn(p) for p in draws])
    lin = 0.0
    for name in ("r", "d", "K"):
        u = params.uncertainty[name]
        hi = f_three(replace(params, **{name: getattr(params, name) + u}), delta_F=delta_F)[0]
        lo = f_three(replace(params, **{name: getattr(params, name) - u}), delta_F=delta_F)[0]
        lin += ((hi - lo) / 2) ** 2
    return {"mean": float(values.mean()), "std": float(values.std(ddof=1)), "linear_std": float(np.sqrt(lin)),
            "n": n}


# ------------------------------------------------------------- equations of motion
def exact_restoring(theta: float, thetadot: float, F: float, params: JointParameters = TABLE) -> float:
    """``zeta thetadot + tau(theta, F)/I`` with the exact torque (scalar floats, for ``solve_ivp``).

    Bind ``F`` and ``params`` with ``functools.partial`` to get the ``restoring``
    callable of :func:`volterra_sym.simulate_second_order` (it pickles).
    """
    length = math.sqrt(params.eps**2 + 4 * params.rd * math.sin(theta / 2) ** 2)
    tau = (params.K * (length - params.eps) + F) / length * params.rd * math.sin(theta)
    return params.zeta * thetadot + tau / params.I


def duffing_restoring(theta: float, thetadot: float, F: float, params: JointParameters = TABLE) -> float:
    """``zeta thetadot + k(F) theta + a(F) theta**3``: the paper's Duffing model (Eq. DuffingO)."""
    k, a = duffing_coefficients(F, params)
    return params.zeta * thetadot + k * theta + a * theta**3


def duffing_coefficients(F: np.ndarray | float, params: JointParameters = TABLE):
    """``(k, a) = (kappa(F)/I, alpha(F)/I)`` per unit inertia, broadcasting over ``F``."""
    (s1, o1), (s3, o3) = (_affine_coefficients(3, params)[n] for n in (1, 3))
    return (s1 * F + o1) / params.I, (s3 * F + o3) / params.I


def simulate_point(point: tuple[str, float, float, str], params: JointParameters = TABLE):
    """Steady response of the joint at one ``(model, F, Omega, method)`` point.

    ``model`` is ``"exact"`` (Eq. Torque, no Taylor approximation) or ``"duffing"``
    (the cubic truncation); ``method`` is ``"converged"`` or ``"paper"`` (see
    :func:`volterra_sym.simulate_second_order`). Module level, so a sweep can ship it to workers:
    ``sweep(functools.partial(simulate_point, params=p), points)``.
    Returns a :class:`~volterra_sym.SimulationResult` (``ok=False`` with a
    reason when the integration fails).
    """
    model, F, Omega, method = point
    if model not in ("exact", "duffing"):
        raise VolterraError(f"`model` must be 'exact' or 'duffing'; got {model!r}")
    if not (np.isfinite(F) and F > 0):
        raise VolterraError(f"`F` must be a positive finite tension (N); got {F!r}")
    law = exact_restoring if model == "exact" else duffing_restoring
    return simulate_second_order(partial(law, F=float(F), params=params), float(Omega), params.Q0,
                                 decay_rate=params.zeta / 2, method=method, harmonics=3)
