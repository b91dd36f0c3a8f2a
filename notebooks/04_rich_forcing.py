# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Rich forcing: the compliant joint under a multi-harmonic fin forcing
#
# The paper forces the compliant joint with one sinusoid and names the next step in its
# conclusion: forcing "with wider frequency spectrum" (a fin's stroke, or ground reaction
# forces, are rich in harmonics) and NOFRFs (Lang & Billings 2005; Peng et al. 2007) to see the
# whole frequency response. This notebook takes the paper's Duffing model of the joint
#
# $$\ddot\theta + \zeta\dot\theta + k(F)\,\theta + a(F)\,\theta^3 = u(t), \qquad
#   u(t) = \sum_{r=1}^{3} A_r \sin(r\Omega t + \phi_r),$$
#
# a periodic forcing with three harmonics, and computes with the Volterra series
#
# 1. the output line spectrum order by order, at the frequencies each order can reach
#    (the output frequency range of Lang & Billings);
# 2. the NOFRFs $G_n(j\omega) = Y_n(j\omega)/U_n(j\omega)$, with $U_n$ the spectrum of $u^n$;
# 3. a comparison with converged simulations, of the Duffing model and of the exact torque.
#
# Conventions: $u(t) = \sum_l U(l)\,e^{j l\Omega t}$ and $y(t) = \sum_M c(M)\,e^{j M\Omega t}$;
# $U(+r) = -j A_r e^{j\phi_r}/2$; the amplitude of harmonic $M \ge 1$ is $2|c(M)|$.

# %%
# %matplotlib inline
import math
from functools import partial

import matplotlib.pyplot as plt
import numpy as np

from paper import joint
from paper.duffing_model import DUFFING, duffing_params
from volterra_sym import Forcing, harmonic_value, multitone_lines, nofrf, output_frequencies, simulate_first_order, sine_lines

# %% [markdown]
# ## 1. The joint and the forcing
# The tension is $F = 0.5\,F_*$ (a hardening spring, $a > 0$); the fundamental is
# $\Omega = \omega_n/2.5$, so that the third harmonic of the forcing sits just above the linear
# resonance $\omega_n = \sqrt{k}$. The harmonic amplitudes are $(1, 0.5, 0.3)$ times four times
# the paper's forcing amplitude $Q_0$ (per unit inertia), to make the nonlinearity visible.

# %%
TABLE = joint.TABLE
F = 0.5 * joint.f_star()
values = {name: float(v) for name, v in duffing_params(F).items()}
omega_n = math.sqrt(values["k"])
Omega = omega_n / 2.5
A = list(4 * TABLE.Q0 * np.array([1.0, 0.5, 0.3]))
phases = [0.0, 0.6, -0.9]
forcing = Forcing.periodic(Omega, A, phases)
lines = sine_lines(A, phases)
print(DUFFING.equation_str())
print({k: round(v, 3) for k, v in values.items()}, f"omega_n = {omega_n:.2f} rad/s, Omega = {Omega:.2f} rad/s")
print("input lines U(r):", {r: np.round(v, 3) for r, v in lines.items()})

# %% [markdown]
# ## 2. Which frequencies each order can reach
# Order $n$ of a line input produces output only at the $n$-fold sums of the input lines
# $\pm1, \pm2, \pm3$: every harmonic of $[-3n, 3n]$. The Duffing model is odd, so its even
# orders vanish and odd orders reach all of $[-3n, 3n]$ (the input has even harmonics); with a
# forcing of odd harmonics only (1 and 3) odd orders would reach only odd harmonics.

# %%
for n in range(1, 6):
    reach = [M for M in output_frequencies(DUFFING, forcing, n) if M >= 0]
    odd_only = [M for M in output_frequencies(DUFFING, Forcing.lines(Omega, {1: lines[1], 3: lines[3]}), n) if M >= 0]
    print(f"order {n}: harmonics {reach if reach else 'none'};  forcing with harmonics 1, 3 only: {odd_only}")

# %% [markdown]
# ## 3. The output spectrum order by order
# `harmonic_value` with a periodic `Forcing` runs the one harmonic recursion on the lines $\pm1..\pm3$. The same lines
# follow from the three-tone result ($\Omega_r = r\Omega$) by summing the coefficients of the
# multi-indices that fall on the same frequency: both ways agree to rounding.

# %%
ORDER, HARMONICS = 9, 14
per = harmonic_value(DUFFING, values, forcing, m=range(HARMONICS + 1), order=ORDER, per_order=True)
tones = {n: np.zeros(HARMONICS + 1, dtype=complex) for n in range(1, 6)}
for (n, m), v in multitone_lines(DUFFING, [Omega, 2 * Omega, 3 * Omega], A, values, order=5, phases=phases).items():
    if 0 <= m[0] + 2 * m[1] + 3 * m[2] <= HARMONICS:  # multi-indices at the same frequency add
        tones[n][m[0] + 2 * m[1] + 3 * m[2]] += v
gap = max(np.max(np.abs(tones[n] - per[n])) / np.max(np.abs(per[n]) + 1e-300) for n in (1, 3, 5))
print(f"recursion on the harmonic lines vs summed 3-tone lines, orders 1..5: max relative difference {gap:.1e}")
raw = multitone_lines(DUFFING, [Omega, 2 * Omega, 3 * Omega], A, values, order=3, phases=phases)
print("3-tone lines of order 3 on 3*Omega:", sorted(m for (n, m) in raw if n == 3 and m[0] + 2 * m[1] + 3 * m[2] == 3))

# %%
M = np.arange(HARMONICS + 1)
fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
ax0.stem(np.arange(1, 4), 2 * np.abs([lines[r] for r in (1, 2, 3)]))
ax0.set_xlabel(r"harmonic $r$ (frequency $r\Omega$)")
ax0.set_ylabel(r"input amplitude $A_r$ (rad/s$^2$)")
ax0.set_title("fin forcing")
for j, n in enumerate(range(1, ORDER + 1, 2)):
    amp = 2 * np.abs(per[n])
    amp[0] /= 2
    keep = amp > 0
    ax1.semilogy(M[keep] + 0.12 * (j - 2), amp[keep], "o", label=f"order {n}")
ax1.set_xlabel(r"output harmonic $M$ (frequency $M\Omega$)")
ax1.set_ylabel(r"$2|c_n(M)|$ (rad)")
ax1.set_title("output spectrum by order")
ax1.legend(ncol=2, fontsize=8)
plt.show()

# %% [markdown]
# ## 4. NOFRFs
# For the given input, $U_n(j\omega)$ is the line spectrum of $u(t)^n$ and
# $G_n(j\omega) = Y_n(j\omega)/U_n(j\omega)$ is a one-dimensional function of frequency that
# carries order $n$: $Y(j\omega) = \sum_n G_n(j\omega)\,U_n(j\omega)$. $G_1$ is the linear FRF
# $H_1(j\omega)$ at the input lines; the higher NOFRFs peak where $\omega$ meets the resonance.

# %%
result = nofrf(DUFFING, values, forcing, order=7)
check = max(abs(result.output(m) - sum(per[n][m] for n in range(1, 8))) for m in range(HARMONICS + 1))
H1 = lambda w: 1 / (values["k"] - w**2 + 1j * values["zeta"] * w)
print(f"sum_n G_n U_n vs the output spectrum: max difference {check:.1e}; "
      f"G_1 vs H_1: {max(abs(result.G[1][r] - H1(r * Omega)) for r in (1, 2, 3)):.1e}")

fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
w = np.linspace(0.05, 1.05 * 21 * Omega, 600)
ax.semilogy(w, np.abs(H1(w)), color="0.7", lw=1, label=r"$|H_1(j\omega)|$")
for n in (1, 3, 5, 7):
    ms = sorted(m for m in result.G[n] if m > 0)
    ax.semilogy([result.frequency(m) for m in ms], np.abs(result.table(n, ms)), "o-", ms=4, label=f"$|G_{n}|$")
ax.axvline(omega_n, ls=":", color="k", lw=0.8)
ax.set_xlabel(r"$\omega$ (rad/s)")
ax.set_ylabel("NOFRF magnitude")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# ## 5. Against simulation
# Converged simulations (DOP853, periodic steady state, Fourier coefficients over whole periods)
# of the Duffing model and of the joint's exact torque. The Duffing simulation agrees with the
# series line by line to the truncation error of order 9; the exact torque differs by its
# $\theta^5$ and higher terms, which the Duffing model leaves out.

# %%
def simulate(law, amplitudes, Om):
    def rhs(t, x):
        u = sum(a_r * math.sin(r * Om * t + p) for r, (a_r, p) in enumerate(zip(amplitudes, phases), start=1))
        return [x[1], u - law(x[0], x[1])]
    return simulate_first_order(rhs, 2, Om, decay_rate=values["zeta"] / 2, harmonics=HARMONICS, samples_per_period=128)


sim_duffing = simulate(partial(joint.duffing_restoring, F=F), A, Omega)
sim_exact = simulate(partial(joint.exact_restoring, F=F), A, Omega)
assert sim_duffing.ok and sim_exact.ok
series = {N: sum(per[n] for n in range(1, N + 1)) for N in range(1, ORDER + 1, 2)}
scale = np.max(np.abs(sim_duffing.c))
for N, c in series.items():
    print(f"order {N}: max |c - c_sim| / max|c_sim| = {np.max(np.abs(c - sim_duffing.c)) / scale:.1e} (Duffing), "
          f"{np.max(np.abs(c - sim_exact.c)) / scale:.1e} (exact torque)")

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
ax0.semilogy(M, np.abs(series[ORDER]), "o", label=f"series, order {ORDER}")
ax0.semilogy(M, np.abs(sim_duffing.c), "x", ms=8, label="simulation, Duffing")
ax0.semilogy(M, np.abs(sim_exact.c), "+", ms=10, label="simulation, exact torque")
ax0.set_xlabel("output harmonic $M$")
ax0.set_ylabel("$|c(M)|$ (rad)")
ax0.legend(fontsize=8)
for N in (1, 3, 5, 7, 9):
    ax1.semilogy(M, np.abs(series[N] - sim_duffing.c) + 1e-18, "o-", ms=3, label=f"order {N}")
ax1.set_xlabel("output harmonic $M$")
ax1.set_ylabel(r"$|c(M) - c_{\rm sim}(M)|$, Duffing")
ax1.legend(fontsize=8, ncol=2)
plt.show()

# %% [markdown]
# ## 6. The harmonics of the response across the fundamental
# The first output harmonics $2|c(M)|$ as the fin frequency sweeps through the band where
# $M\Omega$ crosses the resonance (series of order 7), with simulations at a few points.

# %%
Om_grid = np.linspace(0.2 * omega_n, 1.3 * omega_n, 80)
curves = np.array([harmonic_value(DUFFING, values, Forcing.periodic(Om, A, phases), m=range(6), order=7)
                   for Om in Om_grid])
checks = {Om: simulate(partial(joint.duffing_restoring, F=F), A, Om) for Om in (0.3, 0.55, 1.1) * np.array(omega_n)}
fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
for Mh in range(1, 6):
    line, = ax.semilogy(Om_grid / omega_n, 2 * np.abs(curves[:, Mh]), label=f"$M = {Mh}$")
    for Om, sim in checks.items():
        ax.semilogy(Om / omega_n, 2 * abs(sim.c[Mh]), "x", color=line.get_color())
ax.set_xlabel(r"$\Omega/\omega_n$")
ax.set_ylabel(r"$2|c(M)|$ (rad)")
ax.set_title("series (lines) and simulations (x), Duffing model")
ax.legend(fontsize=8)
plt.show()
