"""Single-harmonic balance and its slow flow: the equations derived with sympy, solved on grids.

For ``u(t) = Q0 sin(Omega t)`` we look for periodic responses
``y(t) = A sin(Omega t + psi)`` (Luo 1997; Nayfeh & Mook, *Nonlinear Oscillations*, 4.1).

Supported ODEs
--------------
:class:`HarmonicBalance` accepts a :class:`~volterra_sym._model.PolynomialODE`
``L(D) y + N(y, y') = B(D) u`` with ``L`` of order exactly 2 (the Krylov-Bogoliubov
slow flow is that of a second-order oscillator), the input entering linearly only
(any ``B(D)``, no monomial containing ``u``), and every nonlinear monomial of **odd**
degree in ``y`` and ``y'`` (``y^3``, ``y^2 y'``, ``y'^3``, ``y^5``, ...). An
even-degree term (``y^2``) creates a static offset and a second harmonic that a
bias-free single harmonic cannot balance; a factor ``y''`` makes the slow flow
implicit. Anything else raises :class:`~volterra_sym.errors.ModelError` naming the term.

Derivation (all by sympy, nothing typed in)
-------------------------------------------
*Balance.* With ``z = exp(j phi)``, ``phi = Omega t + psi``, every ``D^d y`` is
``A [(j Omega)^d z - (-j Omega)^d / z] / (2j)`` and the input is
``Q0 (z/w - w/z)/(2j)``, ``w = exp(j psi)``. Keeping the ``z^{+-1}`` coefficients
of the expanded residual is exact trigonometric averaging: ``P_s(A) = F_s(psi)``,
``P_c(A) = F_c(psi)`` (``sin phi``, ``cos phi`` parts of ``L(D) y + N`` and ``B(D) u``).
Squaring and adding removes ``psi``: the **amplitude polynomial**
``P_s^2 + P_c^2 - Q0^2 |B(j Omega)|^2``, even in ``A``, of degree ``max degree`` in
``X = A^2``. For Duffing ``y'' + zeta y' + k y + a y^3 = u`` it is
``9a^2/16 A^6 + 3(k - Omega^2) a/2 A^4 + [(k - Omega^2)^2 + zeta^2 Omega^2] A^2 - Q0^2``,
a cubic in ``X`` (:attr:`HarmonicBalance.squared_amplitude_polynomial`).

*Slow flow.* Variation of constants with ``y = A sin phi``, ``y' = A Omega cos phi``
and averaging give ``A' = <g cos phi>/Omega``, ``A psi' = -<g sin phi>/Omega``,
``g = y'' + Omega^2 y`` from the ODE. Its fixed points are the balance equations;
at one, with ``psi`` eliminated, stable iff ``trace < 0`` and ``det > 0``, where
``det = G'(X) / (4 l2^2 Omega^2)`` (``G`` the amplitude polynomial in ``X``).

Numerics
--------
Roots in ``X`` at every point at once, in chunks of :data:`CHUNK` points: a cubic
with :func:`~volterra_sym.balance.cubic_real_roots` (closed form, accurate when the
leading coefficient vanishes, e.g. where the cubic stiffness changes sign), higher
degrees with :func:`~volterra_sym.balance.polynomial_real_roots` (companion
matrices); the branch choice is :func:`~volterra_sym.balance._roots._stable_branch`.
"""

from __future__ import annotations

from functools import cached_property
from typing import Callable, Mapping, NamedTuple

import numpy as np
import sympy as sp

from .._harmonics import OMEGA, Q0
from .._model import S, PolynomialODE
from ..errors import ModelError, VolterraError
from ._roots import BRANCHES, _stable_branch, cubic_real_roots, polynomial_real_roots

__all__ = ["AMP", "PSI", "XSQ", "CHUNK", "HarmonicBalance", "BalanceSolution"]

#: Amplitude ``A`` of ``y = A sin(Omega t + psi)``, its phase, and ``X = A^2``.
AMP = sp.Symbol("A", positive=True)
PSI = sp.Symbol("psi", real=True)
XSQ = sp.Symbol("X", positive=True)

_Z, _W = sp.Symbol("z"), sp.Symbol("w")
#: Points per chunk of :meth:`HarmonicBalance.roots`: temporaries stay in cache.
CHUNK = 1 << 14


def _printer():
    """numpy printer writing small integer powers as products (``x**4`` is slow in numpy)."""
    from sympy.printing.numpy import NumPyPrinter

    class _Printer(NumPyPrinter):
        def _print_Pow(self, expr, rational=False):
            if expr.exp.is_Integer and 2 <= expr.exp <= 8:
                return "*".join([self.parenthesize(expr.base, 100)] * int(expr.exp))
            return super()._print_Pow(expr, rational)

    return _Printer({"fully_qualified_modules": False, "inline": True,
                     "allow_unknown_functions": True, "user_functions": {}})


# ---------------------------------------------------------------- derivation
def _first_harmonic(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``(sin, cos)`` Fourier coefficients of a Laurent polynomial in ``z = e^{j phi}``."""
    e = sp.expand(expr)
    c1, cm1 = e.coeff(_Z, 1), e.coeff(_Z, -1)
    return sp.expand(sp.I * (c1 - cm1)), sp.expand(c1 + cm1)


def _check_supported(ode: PolynomialODE) -> None:
    if not isinstance(ode, PolynomialODE):
        raise ModelError(f"`ode` must be a PolynomialODE; got {type(ode).__name__}")
    for p in ode.params:
        if p.name in ("Omega", "Q0", "A", "psi", "X"):
            raise ModelError(f"parameter name {p.name!r} is reserved by harmonic balance; rename it")
    if ode.order != 2:
        raise ModelError(f"harmonic balance needs a second-order linear part: L(s) = {sp.sstr(ode.L)} has order "
                         f"{ode.order}. The slow flow here is that of l2 y'' + l1 y' + l0 y + N(y, y') = B(D) u")
    for m in ode.monomials:
        term, why = m.expr(ode.y, ode.u, ode.t), None
        if m.u_orders:
            why = f"is an input nonlinearity: here the input must enter linearly, through B(D) {ode.u} only"
        elif m.degree % 2 == 0:
            why = (f"has even degree {m.degree}: it creates a static offset and a second harmonic that a "
                   f"bias-free single harmonic A sin(Omega t + psi) cannot balance. Use odd nonlinearities "
                   f"only, or the Volterra series (harmonics)")
        elif max(m.y_orders) >= 2:
            why = (f"contains a derivative of order {max(m.y_orders)} of {ode.y}: the slow flow needs "
                   f"nonlinearities in {ode.y} and its first derivative only")
        if why:
            raise ModelError(f"the term {term} {why}")


def _nonlinear_z(ode: PolynomialODE, A: sp.Expr) -> sp.Expr:
    """``N(y, y')`` for ``y = A sin phi`` as a Laurent polynomial in ``z``: ``D^d y`` is exact."""
    dy = [A * ((sp.I * OMEGA) ** d * _Z - (-sp.I * OMEGA) ** d / _Z) / (2 * sp.I) for d in range(2)]
    return sp.Add(*(m.coeff * sp.Mul(*(dy[d] for d in m.y_orders)) for m in ode.monomials))


def _forcing_z(ode: PolynomialODE) -> sp.Expr:
    """``B(D) Q0 sin(Omega t)`` with ``Omega t = phi - psi``, in ``z`` and ``w = e^{j psi}``."""
    bp, bm = ode.B.subs(S, sp.I * OMEGA), ode.B.subs(S, -sp.I * OMEGA)
    return Q0 * (bp * _Z / _W - bm * _W / _Z) / (2 * sp.I)


def _w_to_trig(expr: sp.Expr) -> sp.Expr:
    cs, sn = sp.cos(PSI), sp.sin(PSI)
    out = sp.expand(expr).xreplace({1 / _W: cs - sp.I * sn}).xreplace({_W: cs + sp.I * sn})
    return sp.expand(out)


def _realness(expr: sp.Expr, what: str) -> sp.Expr:
    if expr.has(sp.I):
        raise ModelError(f"the {what} of the balance is not real ({sp.sstr(expr)}): coefficients must be real")
    return expr


class BalanceSolution(NamedTuple):
    """Every periodic solution at every grid point (last axis: the roots, ascending in ``A``)."""

    amplitude: np.ndarray  #: ``A > 0``, NaN-padded, shape ``(..., degree)``
    stable: np.ndarray  #: True where the root is an asymptotically stable slow-flow fixed point
    phase: np.ndarray  #: ``psi`` in ``(-pi, pi]``, NaN where no root
    eigenvalues: np.ndarray  #: slow-flow Jacobian eigenvalues, shape ``(..., degree, 2)``

    @property
    def bistable(self) -> np.ndarray:
        """True where two or more roots are stable (the observed one depends on history)."""
        return self.stable.sum(axis=-1) >= 2


class HarmonicBalance:
    """Single-harmonic balance of a supported :class:`PolynomialODE` (see the module docstring).

    Parameters
    ----------
    ode : PolynomialODE
        Second order, input entering linearly, odd nonlinearities in ``y`` and ``y'``.

    Raises
    ------
    ModelError
        The ODE is outside the supported class; the message names the term.

    Examples
    --------
    >>> from volterra_sym import PolynomialODE
    >>> import sympy as sp
    >>> t = sp.Symbol("t"); y, u = sp.Function("y")(t), sp.Function("u")(t)
    >>> zeta, k, a = sp.symbols("zeta k a")
    >>> hb = HarmonicBalance(PolynomialODE(y.diff(t, 2) + zeta*y.diff(t) + k*y + a*y**3 - u, y, u))
    >>> sp.factor(hb.squared_amplitude_polynomial.coeff(XSQ, 3))
    9*a**2/16
    """

    def __init__(self, ode: PolynomialODE) -> None:
        _check_supported(ode)
        self.ode = ode
        self.l2 = sp.Poly(ode.L, S).coeff_monomial(S**2)
        lin = ode.L.subs(S, sp.I * OMEGA) * AMP * _Z - ode.L.subs(S, -sp.I * OMEGA) * AMP / _Z
        resid = lin / (2 * sp.I) + _nonlinear_z(ode, AMP)
        ps, pc = _first_harmonic(resid)
        self.P_s: sp.Expr = _realness(ps, "sin component P_s(A)")
        self.P_c: sp.Expr = _realness(pc, "cos component P_c(A)")
        fs, fc = _first_harmonic(_forcing_z(ode))
        self.F_s: sp.Expr = _realness(_w_to_trig(fs), "forcing component F_s(psi)")
        self.F_c: sp.Expr = _realness(_w_to_trig(fc), "forcing component F_c(psi)")
        bmod2 = sp.expand(ode.B.subs(S, sp.I * OMEGA) * ode.B.subs(S, -sp.I * OMEGA))
        self.forcing_modulus2: sp.Expr = _realness(sp.expand(Q0**2 * bmod2), "forcing modulus")

    # ------------------------------------------------------------- symbolic
    @cached_property
    def amplitude_polynomial(self) -> sp.Expr:
        """``P_s(A)^2 + P_c(A)^2 - Q0^2 |B(j Omega)|^2``, even in :data:`AMP`; its roots are the amplitudes."""
        return sp.expand(self.P_s**2 + self.P_c**2 - self.forcing_modulus2)

    @cached_property
    def squared_amplitude_polynomial(self) -> sp.Expr:
        """:attr:`amplitude_polynomial` in ``X = A^2`` (:data:`XSQ`), a polynomial in ``X``."""
        return sp.expand(self.amplitude_polynomial.subs(AMP, sp.sqrt(XSQ)))  # even: odd terms only

    @cached_property
    def coefficients(self) -> tuple[sp.Expr, ...]:
        """Coefficients of :attr:`squared_amplitude_polynomial`, constant term first."""
        poly = sp.Poly(self.squared_amplitude_polynomial, XSQ)
        return tuple(sp.factor(poly.coeff_monomial(XSQ**i)) for i in range(poly.degree() + 1))

    @property
    def degree(self) -> int:
        """Degree of the amplitude polynomial in ``X = A^2``: the number of root slots."""
        return len(self.coefficients) - 1

    @cached_property
    def slow_flow(self) -> tuple[sp.Expr, sp.Expr]:
        """``(dA/dt, dpsi/dt)`` of the averaged (Krylov-Bogoliubov) equations."""
        ode = self.ode
        l1 = sp.Poly(ode.L, S).coeff_monomial(S)
        l0 = sp.Poly(ode.L, S).coeff_monomial(1)
        y = AMP * (_Z - 1 / _Z) / (2 * sp.I)
        yd = AMP * OMEGA * (_Z + 1 / _Z) / 2  # y' from the constraint of variation of constants
        g = (_forcing_z(ode) - l1 * yd - l0 * y - _nonlinear_z(ode, AMP)) / self.l2 + OMEGA**2 * y
        gs, gc = _first_harmonic(g)
        gs, gc = _w_to_trig(gs), _w_to_trig(gc)
        return sp.expand(gc / (2 * OMEGA)), sp.expand(-gs / (2 * OMEGA * AMP))

    @cached_property
    def fixed_point_trig(self) -> tuple[sp.Expr, sp.Expr]:
        """``(cos psi, sin psi)`` at a fixed point, solved from ``F_s = P_s``, ``F_c = P_c``."""
        c, s = sp.symbols("c_psi s_psi")
        eqs = [sp.expand(self.F_s - self.P_s).subs({sp.cos(PSI): c, sp.sin(PSI): s}),
               sp.expand(self.F_c - self.P_c).subs({sp.cos(PSI): c, sp.sin(PSI): s})]
        (sol,) = sp.solve(eqs, [c, s], dict=True)  # linear, determinant Q0^2 |B(j Omega)|^2 != 0
        return sp.cancel(sol[c]), sp.cancel(sol[s])

    @cached_property
    def jacobian(self) -> sp.Matrix:
        """Slow-flow Jacobian ``d(A', psi')/d(A, psi)`` at a fixed point, ``psi`` eliminated."""
        cpsi, spsi = self.fixed_point_trig
        J = sp.Matrix(self.slow_flow).jacobian([AMP, PSI]).subs({sp.cos(PSI): cpsi, sp.sin(PSI): spsi})
        # at the fixed point the psi-dependent forcing equals P_s, P_c: J depends on A only
        return J.applyfunc(lambda e: sp.cancel(sp.expand(e)))

    @cached_property
    def trace(self) -> sp.Expr:
        """Trace of :attr:`jacobian`."""
        return sp.cancel(self.jacobian.trace())

    @cached_property
    def determinant(self) -> sp.Expr:
        """Determinant of :attr:`jacobian`."""
        return sp.cancel(sp.expand(self.jacobian.det()))

    # ------------------------------------------------------------- numeric
    @cached_property
    def _funcs(self) -> dict[str, Callable]:
        args = [OMEGA, Q0, *self.ode.params]
        cpsi, spsi = self.fixed_point_trig

        def fn(a, e):
            return sp.lambdify(a, e, modules="numpy", printer=_printer(), cse=True)
        return {
            "coeffs": fn(args, list(self.coefficients)),
            "stab": fn([AMP, *args], [self.trace, self.determinant]),
            "phase": fn([AMP, *args], sp.atan2(spsi, cpsi)),
        }

    def _args(self, Omega, Q0_, params: Mapping[str, object]) -> tuple[list[np.ndarray], tuple[int, ...]]:
        names = [p.name for p in self.ode.params]
        unknown = sorted(set(params) - set(names))
        if unknown:
            raise VolterraError(f"unknown parameter(s) {', '.join(map(repr, unknown))}; the parameters are {names}")
        missing = [n for n in names if n not in params]
        if missing:
            raise VolterraError(f"missing parameter(s) {', '.join(map(repr, missing))}: pass them as keywords")
        vals = {"Omega": Omega, "Q0": Q0_, **params}
        arrs = {}
        for key, v in vals.items():
            arr = np.asarray(v, dtype=float)
            if not np.all(np.isfinite(arr)):
                raise VolterraError(f"`{key}` must be finite; got non-finite values")
            arrs[key] = arr
        if np.any(arrs["Omega"] <= 0):
            raise VolterraError("`Omega` must be > 0 (rad/s): the slow flow divides by the forcing frequency")
        if np.any(arrs["Q0"] == 0):
            raise VolterraError("`Q0` must be non-zero: without forcing the only periodic response is A = 0")
        ordered = [arrs[k] for k in ["Omega", "Q0", *names]]
        return ordered, np.broadcast_shapes(*(a.shape for a in ordered))

    def coefficient_arrays(self, Omega, Q0, **params) -> np.ndarray:
        """Numeric :attr:`coefficients` on the broadcast grid, shape ``(..., degree + 1)``."""
        args, shape = self._args(Omega, Q0, params)
        return np.stack([np.broadcast_to(c, shape) for c in self._funcs["coeffs"](*args)], axis=-1)

    def _real_X(self, cf: list) -> np.ndarray:
        if self.degree == 1:
            with np.errstate(all="ignore"):
                return np.asarray(-cf[0] / cf[1])[..., None]
        if self.degree == 3:
            return cubic_real_roots(cf[3], cf[2], cf[1], cf[0])
        return polynomial_real_roots(np.stack(np.broadcast_arrays(*cf), axis=-1))

    def _run(self, Omega, Q0_, params: Mapping[str, object], extras: bool) -> BalanceSolution:
        """Evaluate in chunks of :data:`CHUNK` points (temporaries stay cache-sized)."""
        args, shape = self._args(Omega, Q0_, params)
        n, deg = int(np.prod(shape)), self.degree
        flat = [float(a) if a.size == 1 else np.broadcast_to(a, shape).reshape(-1) for a in args]
        A, St = np.empty((n, deg)), np.empty((n, deg), dtype=bool)
        P = np.empty((n, deg)) if extras else None
        E = np.empty((n, deg, 2), dtype=complex) if extras else None
        with np.errstate(all="ignore"):
            for lo in range(0, n, CHUNK):
                ch = [a if isinstance(a, float) else a[lo : lo + CHUNK] for a in flat]
                X = self._real_X(self._funcs["coeffs"](*ch))
                X = np.broadcast_to(X, (min(CHUNK, n - lo), deg))
                Ach = np.sqrt(np.where(X > 0, X, np.nan))
                ex = [a if isinstance(a, float) else a[:, None] for a in ch]
                tr, det = self._funcs["stab"](Ach, *ex)
                A[lo : lo + CHUNK] = Ach
                St[lo : lo + CHUNK] = (tr < 0) & (det > 0) & ~np.isnan(Ach)
                if extras:
                    P[lo : lo + CHUNK] = np.where(np.isnan(Ach), np.nan, self._funcs["phase"](Ach, *ex))
                    tr, det = np.broadcast_to(tr, Ach.shape), np.broadcast_to(det, Ach.shape)
                    disc = np.sqrt((tr * tr / 4 - det).astype(complex))
                    E[lo : lo + CHUNK] = np.stack([tr / 2 + disc, tr / 2 - disc], axis=-1)
        out = (A.reshape(*shape, deg), St.reshape(*shape, deg))
        if not extras:
            return BalanceSolution(*out, None, None)
        return BalanceSolution(*out, P.reshape(*shape, deg), E.reshape(*shape, deg, 2))

    def roots(self, Omega, Q0, **params) -> tuple[np.ndarray, np.ndarray]:
        """Every real positive amplitude and its stability, vectorised (no loop over points).

        Parameters
        ----------
        Omega : array_like
            Forcing frequency (> 0), broadcast with ``Q0`` (non-zero) and ``**params``
            (every parameter of the ODE, by name).

        Returns
        -------
        A : numpy.ndarray
            Shape ``(..., degree)``: amplitudes ``A > 0`` ascending, NaN-padded. Where
            ``B(j Omega) = 0`` the forcing vanishes and no root is reported.
        stable : numpy.ndarray of bool
            Same shape: slow-flow trace < 0 and determinant > 0 (False on padding).

        Raises
        ------
        VolterraError
            Unknown or missing parameter, non-finite value, ``Omega <= 0`` or ``Q0 == 0``.
        """
        sol = self._run(Omega, Q0, params, extras=False)
        return sol.amplitude, sol.stable

    def solve(self, Omega, Q0, **params) -> BalanceSolution:
        """Amplitudes, stability, phases ``psi`` and slow-flow eigenvalues (see :meth:`roots`)."""
        return self._run(Omega, Q0, params, extras=True)

    def amplitude(self, Omega, Q0, *, branch: str = "max-stable", **params) -> np.ndarray:
        """The observed amplitude under a stated choice of branch.

        Parameters
        ----------
        branch : {"max-stable", "min-stable", "unique-stable"}
            Where several roots are stable (bistable region, see :meth:`bistable`),
            ``"max-stable"`` (default) returns the largest stable amplitude: the resonant
            branch, reached by sweeping a hardening oscillator up in frequency or
            starting from large amplitude; ``"min-stable"`` the smallest;
            ``"unique-stable"`` NaN wherever the stable root is not unique. Points with
            no stable root are NaN for every choice. All roots: :meth:`solve`. Caveat:
            for a softening cubic (``a < 0``) a "stable" large branch can lie beyond the
            escape amplitude ``sqrt(-k/a)``; the true motion escapes there (tested).

        Raises
        ------
        VolterraError
            Unknown branch, or bad inputs as in :meth:`roots`.
        """
        if branch not in BRANCHES:
            raise VolterraError(f"`branch` must be one of {BRANCHES}; got {branch!r}")
        return _stable_branch(*self.roots(Omega, Q0, **params), branch)

    def bistable(self, Omega, Q0, **params) -> np.ndarray:
        """Boolean map: True where two or more periodic solutions are stable."""
        return self.roots(Omega, Q0, **params)[1].sum(axis=-1) >= 2

    def controlled(self, param_map: Callable[[np.ndarray], Mapping[str, object]], Q0: object, *,
                   branch: str = "max-stable", **fixed: object) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        """``amplitude_fn(control, Omega)`` for :func:`~volterra_sym.balance.line_of_maxima`.

        Parameters
        ----------
        param_map : callable
            ``control -> {name: value}`` for the parameters that depend on the control
            (e.g. tension ``F -> {"k": k(F), "a": a(F)}``), broadcasting over arrays.
        Q0, fixed, branch
            The forcing amplitude, the other parameters, and the branch of :meth:`amplitude`.
        """
        if not callable(param_map):
            raise VolterraError(f"`param_map` must be callable control -> dict; got {type(param_map).__name__}")

        def amplitude_fn(control, Omega):
            return self.amplitude(Omega, Q0, branch=branch, **{**fixed, **dict(param_map(np.asarray(control, float)))})

        return amplitude_fn
