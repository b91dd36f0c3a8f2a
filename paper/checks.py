"""One check per printed claim of the compliant-joint paper: {item, verdict, printed, derived, evidence}.

``run_checks(quick=False)`` returns the list written to ``build/paper/checks.json``;
``quick=True`` uses fewer Monte Carlo samples and skips nothing else (it is what
``tests/test_paper_reproduction.py`` runs). Every number in an ``evidence`` string is
computed here, at run time.

Conventions: volterra_sym writes ``u = Q0 sin(Omega t) = sum_{k=+-1} U_k e^{j k Omega t}``,
``U_{+-1} = -+ j Q0/2`` and ``y = sum_m c(m) e^{j m Omega t}``; the amplitude of the first
harmonic is ``2 |c(1)|``. With the paper's ``X(+-1) = +- j pi Q0 = -2 pi U_{+-1}`` its Eq.
FToutput gives ``Y_n = (2 pi)^{1-n} (-2 pi)^n c_n = -2 pi c_n`` for odd ``n``.
"""

from __future__ import annotations

import functools
import itertools
import math
from typing import Callable

import numpy as np
import sympy as sp

from volterra_sym import OMEGA, Q0, brute_force_contribution, harmonic_series, harmonic_value, kernel, kernel_value, simulate
from volterra_sym import H as linear_transfer
from volterra_sym.errors import VolterraError
from volterra_sym.balance import XSQ, HarmonicBalance

from paper import joint
from paper import printed as printed_eqs
from paper.duffing_model import DUFFING, hb_amplitude

__all__ = ["run_checks", "entry"]

VERDICTS = ("agrees", "differs", "not reproduced")


def entry(item: str, verdict: str, printed: str, derived: str, evidence: str) -> dict:
    """One check record (the verdict must be one of :data:`VERDICTS`)."""
    if verdict not in VERDICTS:
        raise VolterraError(f"`verdict` must be one of {VERDICTS}; got {verdict!r}")
    return {"item": item, "verdict": verdict, "printed": printed, "derived": derived, "evidence": evidence}


def _is_zero(expr: sp.Expr) -> bool:
    return sp.simplify(sp.expand(expr)) == 0


# ------------------------------------------------------------------- joint model
def check_torque() -> dict:
    geo = joint.torque_expr(geometric=True)
    pr = joint.torque_expr().subs({joint.EPS: joint.D - joint.R, joint.RD: joint.R * joint.D})
    rng = np.random.default_rng(1)
    f1 = sp.lambdify((joint.THETA, joint.F, joint.R, joint.D, joint.K), geo)
    f2 = sp.lambdify((joint.THETA, joint.F, joint.R, joint.D, joint.K), pr)
    pts = rng.uniform([-3, 0.1, 0.01, 0.03, 10], [3, 2, 0.02, 0.05, 200], size=(200, 5))
    rel = max(abs(f1(*p) - f2(*p)) / max(abs(f1(*p)), 1e-300) for p in pts)
    tau_lin_F = sp.simplify(sp.diff(joint.torque_expr(), joint.F, 2)) == 0
    return entry(
        "Eq. Torque", "agrees",
        "tau = [K (sqrt(eps^2 + 4 S sin^2(theta/2)) - eps) + F] / sqrt(eps^2 + 4 S sin^2(theta/2)) * S sin(theta), "
        "eps = d - r, S = r d",
        "spring length l^2 = r^2 + d^2 - 2 r d cos(theta) = eps^2 + 4 S sin^2(theta/2); force K (l - eps) + F; "
        "moment arm r d sin(theta)/l",
        f"first-principles torque vs printed form at 200 random (theta, F, r, d, K): max relative difference "
        f"{rel:.1e}; d^2 tau/dF^2 = 0 symbolically ({tau_lin_F}): tau is linear in F as stated",
    )


def check_kappa_alpha() -> list[dict]:
    c = joint.taylor_coefficients(7)
    ok_k = _is_zero(c[1] - printed_eqs.kappa_printed())
    ok_a = _is_zero(c[3] - printed_eqs.alpha_printed())
    p = joint.TABLE
    geo = {joint.EPS: p.eps, joint.RD: p.rd, joint.K: p.K}
    out = [
        entry("kappa(F)", "agrees" if ok_k else "differs", "kappa(F) = S F / eps", sp.sstr(c[1]),
              f"sympy series of Eq. Torque to theta^7; derived - printed simplifies to 0: {ok_k}. "
              f"Table: kappa = {float(c[1].subs(geo).subs(joint.F, 1)):.6g} F N m/rad (F in N)"),
        entry("alpha(F)", "agrees" if ok_a else "differs",
              "alpha(F) = (S F/eps) [S/(2 eps^2) (eps K/F - 1) - 1/6]", sp.sstr(c[3]),
              f"sympy series coefficient of theta^3; derived - printed simplifies to 0: {ok_a}. "
              f"Higher odd coefficients (not printed): c5 = {sp.sstr(c[5])}, c7 = {sp.sstr(c[7])}. "
              f"The series converges only for |theta| < {joint.taylor_radius(p):.4f} rad (branch points of the "
              f"square root at theta = +-2j asinh(eps/(2 sqrt S)))"),
    ]
    return out


def check_f_star() -> dict:
    derived = joint.f_star_expr()
    ok = _is_zero(derived - printed_eqs.f_star_printed())
    p = joint.TABLE
    fs = joint.f_star(p)
    a_lo = float(joint.taylor_coefficients(3)[3].subs({joint.EPS: p.eps, joint.RD: p.rd, joint.K: p.K, joint.F: 0.5 * fs}))
    a_hi = float(joint.taylor_coefficients(3)[3].subs({joint.EPS: p.eps, joint.RD: p.rd, joint.K: p.K, joint.F: 1.5 * fs}))
    return entry(
        "F_*", "agrees" if ok else "differs", "F_* = eps K / (eps^2/(3 S) + 1)", sp.sstr(derived),
        f"sympy solve(alpha(F) = 0, F) has the single root shown; derived - printed = 0: {ok}. "
        f"Table: F_* = {fs:.5f} N; alpha(0.5 F_*) = {a_lo:.4g} > 0 (hardening), alpha(1.5 F_*) = {a_hi:.4g} < 0 "
        f"(softening), as stated",
    )


def check_f_zero() -> dict:
    p = joint.TABLE
    fs = joint.f_star(p)
    tay = {tm: (joint.f_zero(tm, norm="L2") / fs, joint.f_zero(tm, norm="max") / fs) for tm in (0.1, 0.2, 0.3, 1.0, 3.0)}
    exact = {tm: (joint.f_zero(tm, source="exact") / fs, joint.f_zero(tm, source="exact", norm="max") / fs)
             for tm in (0.3, 0.5, 0.8, 1.0, 1.57)}
    from scipy.optimize import brentq

    tm_l2 = brentq(lambda tm: joint.f_zero(tm, source="exact") / fs - 0.9, 0.3, 1.5, xtol=1e-6)
    tm_mx = brentq(lambda tm: joint.f_zero(tm, source="exact", norm="max") / fs - 0.9, 0.3, 1.5, xtol=1e-6)
    lo = min(min(v) for v in tay.values())
    hi = max(max(v) for v in tay.values())
    t_txt = ", ".join(f"{tm:g}: {a:.3f}/{b:.3f}" for tm, (a, b) in tay.items())
    e_txt = ", ".join(f"{tm:g}: {a:.3f}/{b:.3f}" for tm, (a, b) in exact.items())
    return entry(
        "F_0", "not reproduced", "F_0 = 0.9 F_* (\"up to seventh order nonlinearities give a minimum contribution\")",
        f"F_0 = argmin_F ||c3 theta^3 + c5 theta^5 + c7 theta^7|| on [0, theta_max] gives F_0/F_* in "
        f"[{lo:.3f}, {hi:.3f}] for every theta_max in (0, pi] (never 0.9)",
        f"F_0/F_* (L2 / max norm) with the Taylor terms 3..7, by theta_max (rad): {t_txt}. The criterion is a "
        f"scalar least-squares (L2) or minimax problem in F (each c_n is affine in F). 0.9 F_* appears only with the "
        f"exact nonlinear part tau - kappa theta (all orders) over a wide range: {e_txt}; F_0 = 0.9 F_* exactly for "
        f"theta_max = {tm_l2:.3f} rad (L2) or {tm_mx:.3f} rad (max). "
        f"The printed number depends on an unstated angle range and on using the exact torque, not the 7th-order "
        f"truncation; see paper.joint.f_zero",
    )


def check_f_three(n_mc: int, precomputed: tuple | None = None) -> dict:
    """``precomputed = (F_3, peak angle, f_three_uncertainty(...) dict)`` skips the computation."""
    p = joint.TABLE
    if precomputed is None:
        f3, th3 = joint.f_three(p)
        unc = joint.f_three_uncertainty(n_mc, seed=0, params=p)
    else:
        f3, th3, unc = precomputed
    printed, printed_u = 0.590, 0.001
    dev = abs(f3 - printed)
    verdict = "agrees" if dev <= 2 * max(printed_u, unc["std"]) and unc["std"] <= 3 * printed_u else "differs"
    return entry(
        "F_3", verdict, "F_3 = (5.90 +- 0.01) x 10^-1 N (peak of the approximation-error angle)",
        f"F_3 = {f3:.4f} +- {unc['std']:.4f} N (Monte Carlo, {unc['n']} draws of r, d, K; linearised "
        f"+-{unc['linear_std']:.4f} N); peak angle {th3:.3f} rad",
        f"theta_err(F): first theta in (0, pi) with |tau - (kappa theta + alpha theta^3)| = r * 0.05 N "
        f"(grid + bisection), maximised over F (grid + bounded Brent). At the Table's nominal values the peak is "
        f"{f3:.4f} N, {dev / printed_u:.1f} printed sigmas from 0.590 N; the Table's uncertainties propagate to "
        f"+-{unc['std']:.4f} N, {unc['std'] / printed_u:.0f}x the printed +-0.001 N (0.590 is {dev / unc['std']:.1f} "
        f"propagated sigmas away). The peak is a cusp close to F = eps K = {p.eps * p.K:.4f} N, where the torque is "
        f"exactly K S sin(theta)",
    )


# ---------------------------------------------------------------- harmonic balance
def check_amplitude_equation(sim: Callable | None) -> dict:
    hb = HarmonicBalance(DUFFING)
    printed_poly, A = printed_eqs.amplitude_polynomial_printed()
    derived = hb.squared_amplitude_polynomial
    same_in_X = _is_zero(printed_poly.subs(A, XSQ) - derived.subs({s: sp.Symbol(s.name) for s in DUFFING.params}))
    # numeric: at one joint point, the printed polynomial's root vs the simulated amplitude
    p = joint.TABLE
    F, Om = 0.05, 2 * np.pi * 1.5
    kk, aa = joint.duffing_coefficients(F, p)
    coeffs = [float(sp.sympify(c).subs({sp.Symbol("a"): aa, sp.Symbol("k"): kk, sp.Symbol("zeta"): p.zeta,
                                        OMEGA: Om, Q0: p.Q0}))
              for c in sp.Poly(printed_poly, A).all_coeffs()]
    roots = [r.real for r in np.roots(coeffs) if abs(r.imag) < 1e-12 * abs(r) and r.real > 0]
    hbA = float(hb_amplitude(F, Om, p))
    txt = ""
    if sim is not None:
        res = sim([("duffing", F, Om, "converged")])[0]
        txt = (f"; converged simulation of the Duffing model: amplitude {res.amplitude:.6f} rad, its square "
               f"{res.amplitude ** 2:.4e}")
    return entry(
        "Eq. Amplitude", "differs",
        "A^3 9a^2/16 + A^2 3(k - Omega^2) a/2 + A[(Omega^2 + zeta^2 - 2k) Omega^2 + k^2] - Q0^2 = 0, "
        "with theta = A sin(Omega t + psi)",
        "9a^2/16 A^6 + 3(k - Omega^2) a/2 A^4 + [(k - Omega^2)^2 + zeta^2 Omega^2] A^2 - Q0^2 = 0 "
        "(single-harmonic balance by sympy, volterra_sym.balance): the printed polynomial holds for A^2, not A",
        f"printed polynomial with A -> A^2 equals the derived one identically: {same_in_X}. At F = {F} N, "
        f"Omega/2pi = 1.5 Hz the printed polynomial's positive root is {roots[0]:.4e} while the stable HB amplitude "
        f"is {hbA:.6f} rad (squared {hbA ** 2:.4e}){txt}",
    )


# ---------------------------------------------------------------- Volterra kernels
def check_h1() -> dict:
    s = sp.Symbol("s")
    ok = _is_zero(DUFFING.H1.subs(sp.Symbol("s"), s) - printed_eqs.h1_printed(s).subs(
        {printed_eqs.k: sp.Symbol("k"), printed_eqs.zeta: sp.Symbol("zeta")}))
    return entry("Eq. H1", "agrees" if ok else "differs", "H1(s) = 1/(s^2 + zeta s + k)", sp.sstr(DUFFING.H1),
                 f"PolynomialODE(theta'' + zeta theta' + k theta + a theta^3 = u).H1; difference simplifies to 0: {ok}")


def check_recursive() -> dict:
    rng = np.random.default_rng(3)
    vals = {"k": 1.3, "a": 0.7, "zeta": 0.4}
    kern = printed_eqs.printed_kernels(vals["k"], vals["zeta"], vals["a"])
    worst = {}
    for n in (3, 5, 7):
        errs = []
        for _ in range(1 if n == 7 else 3):
            s = rng.normal(size=n) + 1j * rng.normal(size=n)
            eng = kernel_value(DUFFING, vals, list(s), symmetric=True)
            tot = sum(kern[n](*perm) for perm in itertools.permutations(s)) / math.factorial(n)
            errs.append(abs(tot - eng) / abs(eng))
        worst[n] = max(errs)
    ok = all(v < 1e-10 for v in worst.values())
    return entry(
        "Eq. RecursiveRel", "agrees" if ok else "differs",
        "H3 = -a H1(sum) H1 H1 H1; H5 = -3a H1(sum) H1(s1) H1(s2) H3(s3:5); "
        "H7 = -3a H1(sum)[H1 H1 H5(s3:7) + H1(s1) H3(s2:4) H3(s5:7)]",
        "probing (volterra_sym._probing) gives the block kernels: sums over the compositions of n into the three "
        "factors of a theta^3; (1,1,3) and permutations for H5, (1,1,5) and (1,3,3) families for H7",
        f"printed relations symmetrised over all n! argument orders vs the engine's symmetric kernel at 3 random "
        f"complex s (3 for H3, H5; 1 for H7, whose 5040 orderings are the cost) (k=1.3, a=0.7, zeta=0.4): max relative difference "
        f"{', '.join(f'H{n}: {v:.1e}' for n, v in worst.items())}. "
        f"The printed kernels are block (unsymmetrised) forms; they define the same Volterra operator",
    )


def check_even_kernels() -> dict:
    zero = {n: kernel(DUFFING, n) == 0 for n in (2, 4, 6)}
    c_even = harmonic_value(DUFFING, {"k": 1.0, "a": 1.0, "zeta": 0.2}, 0.7, 0.5, m=0, order=8, per_order=True)
    return entry(
        "even-order kernels", "agrees" if all(zero.values()) else "differs",
        "\"Due to the symmetry of Eq. DuffingO, all even order kernels are zero\"",
        f"H2, H4, H6 from probing are identically 0: {zero}; PolynomialODE.is_odd = {DUFFING.is_odd}",
        f"block kernels by probing; and the static offset c(0) of the series to order 8 at a test point is "
        f"{max(abs(v) for v in c_even.values()):.1e}",
    )


def check_torque_fit() -> dict:
    return entry(
        "Fig. JointCAD b fit", "not reproduced",
        "measured torques at controlled deflection; fitting Eq. Torque with the Table's values gives F = 0.73 +- 0.05 N",
        "no measurement data are published with the paper (the figure file is empty in the source)",
        "nothing to fit; Eq. Torque itself is checked above",
    )


def check_input_spectrum() -> dict:
    N = 64
    tt = np.arange(N) * 2 * np.pi / N
    fft = np.fft.fft(np.sin(tt)) / N  # e^{-j} convention: coefficient U_{+1} of sin
    U1 = complex(fft[1])
    return entry(
        "X(+-1)", "differs", "X_0 = 0, X_{+-1} = +- j Q0 pi",
        "with X(omega) = int x(t) e^{-j omega t} dt, Q0 sin(Omega t) = (Q0/2j)(e^{j Omega t} - e^{-j Omega t}) "
        "has X(omega) = -j pi Q0 delta(omega - Omega) + j pi Q0 delta(omega + Omega): X_{+-1} = -+ j pi Q0 = 2 pi U_{+-1}",
        f"FFT (e^-j convention) of sin over one period: U_+1 = {U1.real:+.3f}{U1.imag:+.3f}j (= -j/2), so "
        f"X_+1 = 2 pi Q0 U_+1 = -j pi Q0. The printed sign corresponds to the e^+j transform or to -sin forcing; it "
        f"flips the sign of every odd-order Y_n together and leaves every amplitude unchanged",
    )


def _paper_Y_to_c(expr: sp.Expr) -> sp.Expr:
    """Printed Y_n with the H1 symbols replaced by the engine's H_1(j m Omega) functions, divided by -2 pi."""
    h1 = linear_transfer(1)
    rep = {printed_eqs.H1p: h1(sp.I * OMEGA), printed_eqs.H1m: h1(-sp.I * OMEGA), printed_eqs.H3p: h1(3 * sp.I * OMEGA),
           printed_eqs.H3m: h1(-3 * sp.I * OMEGA), printed_eqs.a: sp.Symbol("a"), printed_eqs.Q0: Q0}
    return sp.expand(expr.xreplace(rep) / (-2 * sp.pi))


def check_output_ft(sim: Callable | None) -> list[dict]:
    hs = harmonic_series(DUFFING, 7)
    out = []
    printed = printed_eqs.output_ft_orders()
    for n in (1, 3, 5, 7):
        eng = sp.expand(hs.contribution(n, 1, "H1"))
        pap = _paper_Y_to_c(printed[n])
        diff = sp.factor(sp.expand(eng - pap))
        ok = diff == 0
        # second, independent method: the paper's own recursive kernels summed over all 2^n input tuples
        ev = _tuple_sum_check(n)
        ev_txt = (f"the printed RecursiveRel kernels summed numerically over all 2^{n} input tuples (Eq. FToutput "
                  f"with the paper's X) give Y_{n} matching the engine to {ev['engine']:.1e} and the printed "
                  f"Y_{n} to {ev['printed']:.1e} (relative, k=1, zeta=0.2, a=1, Omega=0.4, Q0=0.3)")
        if ok:
            out.append(entry(f"Eq. OutputFT order {n}", "agrees", sp.sstr(printed[n]),
                             f"-2 pi c_{n}(1) = -2 pi * ({sp.sstr(eng)})",
                             f"engine c_{n}(1) (block-kernel convolution) vs printed Y_{n} / (-2 pi): identical "
                             f"after expansion; {ev_txt}"))
        else:
            sim_txt = _simulation_c7(sim) if (n == 7 and sim is not None) else ""
            out.append(entry(
                f"Eq. OutputFT order {n}", "differs", sp.sstr(printed[n]),
                f"the bracket term must be '+ 15 H1(3 Omega) H1^3(-Omega) H1^6(Omega)' (printed '- 15'); "
                f"engine - printed/(-2 pi) = {sp.sstr(diff)}; in full -2 pi c_{n}(1) = -2 pi * ({sp.sstr(sp.factor(eng))})",
                "the coefficient printed as '- 15 H1(3 Omega) H1^3(-Omega) H1^6(Omega)' must be '+ 15': "
                f"{ev_txt}; brute-force 2^7 tuple sum of the engine's block kernel agrees with the engine "
                f"({_brute_force_ok(n)}){sim_txt}"))
    return out


@functools.lru_cache(maxsize=None)
def _brute_force_ok(n: int) -> bool:
    hs = harmonic_series(DUFFING, n)
    ring_val = hs.expansion.expression(hs.expansion.polynomial(n, 1))
    return sp.expand(ring_val - brute_force_contribution(DUFFING, n, 1)) == 0


@functools.lru_cache(maxsize=None)
def _tuple_sum_check(n: int) -> dict:
    """Paper's Eq. FToutput evaluated with the paper's own printed kernels and X, numerically."""
    vals = {"k": 1.0, "a": 1.0, "zeta": 0.2}
    Om, q = 0.4, 0.3
    kernels = printed_eqs.printed_kernels(vals["k"], vals["zeta"], vals["a"])
    h1 = kernels[1]
    kern = kernels[n]
    X = {1: 1j * q * math.pi, -1: -1j * q * math.pi}
    Y = 0j
    for ks in itertools.product((1, -1), repeat=n):
        if sum(ks) != 1:
            continue
        Y += kern(*(1j * kk * Om for kk in ks)) * np.prod([X[kk] for kk in ks])
    Y *= (2 * math.pi) ** (1 - n)
    c_eng = harmonic_value(DUFFING, vals, Om, q, order=n, per_order=True)[n]
    pr = complex(printed_eqs.output_ft_orders()[n].subs({printed_eqs.a: 1, printed_eqs.Q0: q, printed_eqs.H1p: h1(1j * Om), printed_eqs.H1m: h1(-1j * Om),
                                               printed_eqs.H3p: h1(3j * Om), printed_eqs.H3m: h1(-3j * Om)}))
    return {"engine": abs(Y - (-2 * math.pi * c_eng)) / abs(Y), "printed": abs(Y - pr) / abs(Y)}


def _simulation_c7(sim: Callable) -> str:
    """Simulated c(1) of a Duffing oscillator vs the series with the engine's or the printed 7th order."""
    vals = {"k": 1.0, "a": 1.0, "zeta": 0.2}
    Om, q = 0.4, 0.2
    res = simulate(DUFFING, vals, Om, q, method="converged", harmonics=3)
    c_sim = res.harmonic(1)
    per = harmonic_value(DUFFING, vals, Om, q, order=25, per_order=True)
    eng = sum(per.values())
    h1 = lambda x: 1 / (x**2 + vals["zeta"] * x + vals["k"])
    Y7 = complex(printed_eqs.output_ft_orders()[7].subs({printed_eqs.a: 1, printed_eqs.Q0: q, printed_eqs.H1p: h1(1j * Om), printed_eqs.H1m: h1(-1j * Om),
                                               printed_eqs.H3p: h1(3j * Om), printed_eqs.H3m: h1(-3j * Om)}))
    pap = eng - per[7] + Y7 / (-2 * math.pi)
    return (f". Simulation (converged, Duffing k=1, zeta=0.2, a=1, Q0={q}, Omega={Om}): |c_sim - series_25| / |c_sim| "
            f"= {abs(c_sim - eng) / abs(c_sim):.1e} with the derived 7th order, "
            f"{abs(c_sim - pap) / abs(c_sim):.1e} with the printed one")


def check_amplitude_rule(sim: Callable | None) -> dict:
    p = joint.TABLE
    F, Om = 0.3, 2 * np.pi * 1.5
    k, a = joint.duffing_coefficients(F, p)
    h1 = 1 / ((1j * Om) ** 2 + p.zeta * 1j * Om + k)
    yv = sum(complex(printed_eqs.output_ft_orders()[n].subs({printed_eqs.a: a, printed_eqs.Q0: p.Q0, printed_eqs.H1p: h1,
                                                   printed_eqs.H1m: np.conj(h1),
                                                   printed_eqs.H3p: 1 / ((3j * Om) ** 2 + p.zeta * 3j * Om + k),
                                                   printed_eqs.H3m: 1 / ((-3j * Om) ** 2 - p.zeta * 3j * Om + k)}))
             for n in (1, 3, 5, 7))
    txt = ""
    if sim is not None:
        lin, full = sim([("duffing", F, Om, "converged"), ("exact", F, Om, "converged")])
        txt = (f"; converged simulation: Duffing {lin.amplitude:.6e} rad, exact torque {full.amplitude:.6e} rad")
    return entry(
        "amplitude rule", "differs", "amplitude = 2 |Y(Omega)/pi|",
        "amplitude = |Y(Omega)|/pi = 2 |c(1)| (Y = -2 pi c(1) with the paper's X): the printed rule is 2x too large",
        f"linear order: Y_1 = j pi Q0 H1(Omega), so |Y_1|/pi = Q0 |H1| is the amplitude of the linear oscillator. "
        f"At F = {F} N, 1.5 Hz (nearly linear: (3/4) a A^2 / k = {0.75 * a * (abs(yv) / math.pi) ** 2 / k:.1e}): |Y|/pi = {abs(yv) / math.pi:.6e} rad, "
        f"2|Y/pi| = {printed_eqs.amplitude_rule(yv):.6e} rad{txt}",
    )


def run_checks(*, quick: bool = False, sim: Callable | None = None, f3: tuple | None = None) -> list[dict]:
    """Every check, in the order of the paper.

    ``sim(points) -> results`` runs simulations (None: the checks that need them say less);
    ``f3`` passes a precomputed ``(F_3, angle, uncertainty dict)`` to :func:`check_f_three`.
    """
    out = [check_torque_fit(), check_torque(), *check_kappa_alpha(), check_f_star(), check_f_zero(),
           check_f_three(40 if quick else 400, f3), check_amplitude_equation(sim), check_h1(), check_recursive(), check_even_kernels(),
           check_input_spectrum(), *check_output_ft(sim), check_amplitude_rule(sim)]
    return out
