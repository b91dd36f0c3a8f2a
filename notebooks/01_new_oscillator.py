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
# # A new oscillator from scratch
#
# This notebook takes an oscillator that has no derivation file, no generated module and no
# `make` target, and in a few cells gets its Volterra kernels, fast numpy evaluators, plots of its
# harmonics, a check against simulation, and a map of where the series can be trusted.
#
# The system is the **Helmholtz–Duffing oscillator** (quadratic and cubic stiffness, per unit mass)
#
# $$\ddot y + \zeta \dot y + k y + b y^2 + a y^3 = u(t), \qquad u(t) = Q_0 \sin(\Omega t).$$
#
# The quadratic term makes the potential asymmetric: the steady response has a static offset
# $c(0)$ and even harmonics, as well as odd ones. Conventions (used everywhere in volterra_sym):
# $y(t) = \sum_m c(m)\, e^{j m \Omega t}$, and the amplitude of harmonic $m \ge 1$ is $2|c(m)|$.

# %%
# %matplotlib inline
import numpy as np
import sympy as sp
from IPython.display import display

import volterra_sym as vs
from volterra_sym import plotting as vp
from volterra_sym.codegen import compile_module
from volterra_sym import simulate

# %% [markdown]
# ## 1. Define the ODE
# Write the equation with sympy, everything on one side (or as `sp.Eq`). `PolynomialODE` parses
# it once: the linear operator $L(s)$, the input operator $B(s)$ and the nonlinear monomials.

# %%
t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, b, a = sp.symbols("k zeta b a")

ode = vs.PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + b * y**2 + a * y**3 - u, y, u)
display(ode)
print(ode.summary())

# %% [markdown]
# ## 2. Kernels
# Harmonic probing gives each kernel $H_n(s_1, \dots, s_n)$ from the lower ones. The relations
# are in *block* form (products of lower kernels on consecutive argument blocks), which defines
# the same Volterra operator as the symmetric kernel and is far smaller.

# %%
for n in (1, 2, 3):
    display(vs.kernel_relation(ode, n))

# %% [markdown]
# The explicit second-order kernel, written with $H_1$ as the textbooks do, and fully explicit:

# %%
display(vs.kernel(ode, 2, h1=True))
display(vs.kernel(ode, 2))

# %% [markdown]
# Each order's contribution $c_n(m)$ to harmonic $m$ of the output, in closed form. The static
# offset and the second harmonic start at order 2, the third harmonic at order 3:

# %%
series = vs.harmonic_series(ode, 3)
for n, m in [(2, 0), (2, 2), (3, 1), (3, 3)]:
    print(f"c_{n}({m}) =")
    display(series.contribution(n, m))

# %% [markdown]
# ## 3. Fast evaluators, in memory
# `compile_module` runs the same code generator as `make derive` (same templates, same
# contract, same numbers) and returns the module without writing any file. Every argument
# broadcasts numpy-style.

# %%
mod = compile_module(ode, name="helmholtz_duffing_nb", orders=9, harmonics=(0, 1, 2, 3))
print(mod.EQUATION, "| arguments:", mod.ARGUMENTS, "| orders up to", mod.MAX_ORDER)
p = dict(k=1.0, zeta=0.2, b=0.4, a=0.5)  # single well: b**2 < 3 a k
print("c(1) at Omega = 1.5, Q0 = 0.1:", complex(mod.harmonic(1.5, Q0=0.1, m=1, **p)))

# %% [markdown]
# The second-order kernel on the imaginary axis, $|H_2(j\omega_1, j\omega_2)|$: ridges where
# $\omega_1$, $\omega_2$ or $\omega_1 + \omega_2$ hits the linear resonance $\sqrt{k} = 1$.
# The generated `H2` and the engine's kernel program agree:

# %%
w = np.linspace(-2.5, 2.5, 161)
fig, ax, _ = vp.kernel_map(mod.H2, w, kwargs=dict(k=p["k"], zeta=p["zeta"], b=p["b"], a=p["a"]),
                           title="Helmholtz-Duffing $H_2$ (symmetrised)")
s1, s2 = 0.7j, -1.3j
prog_value = vs.kernel_value(ode, p, (s1, s2), symmetric=False)
assert abs(complex(mod.H2(s1, s2, **{kk: p[kk] for kk in mod.KERNEL_ARGUMENTS})) - prog_value) < 1e-12 * abs(prog_value)

# %% [markdown]
# ## 4. Amplitude response and harmonics, checked against simulation
# At a moderate forcing $Q_0 = 0.1$ the series converges across the band. Circles are
# time-domain simulations (`volterra_sym.simulate`: DOP853, transient discarded, Fourier
# coefficients by projection over whole periods). Note the super-harmonic resonances: the
# second and third harmonics peak at $\Omega = 1/2$ (where $2\Omega$ hits $\sqrt{k} = 1$), the
# third shows a shoulder at $\Omega = 1/3$.

# %%
Q0 = 0.1
Om = np.linspace(0.2, 2.0, 400)
amps = {m: mod.amplitude(Om, Q0=Q0, m=m, **p) for m in (1, 2, 3)}
amps[0] = np.abs(mod.harmonic(Om, Q0=Q0, m=0, **p))  # the static offset |c(0)|
W_sim = np.array([0.33, 0.5, 0.8, 1.2, 1.7])
sims = [simulate(ode, p, w_, Q0, harmonics=3) for w_ in W_sim]
assert all(r.ok for r in sims), [r.reason for r in sims if not r.ok]
sim_points = {m: (W_sim, np.array([(1 if m == 0 else 2) * abs(r.c[m]) for r in sims])) for m in (0, 1, 2, 3)}
fig, ax = vp.harmonics_response(Om, amps, simulation=sim_points)
ax.set_title(f"Helmholtz-Duffing, $Q_0$ = {Q0}, Volterra series to order {mod.MAX_ORDER}")

# %%
print(" Omega   rho    rel. error of c(0), c(1), c(2), c(3) (series vs simulation)")
for w_, r in zip(W_sim, sims):
    series_c = [complex(mod.harmonic(w_, Q0=Q0, m=m, **p)) for m in range(4)]
    err = [abs(series_c[m] - r.c[m]) / abs(r.c[m]) for m in range(4)]
    rho = float(mod.convergence(w_, Q0=Q0, **p))
    print(f"{w_:6.2f}  {rho:5.2f}  " + "  ".join(f"{e:8.1e}" for e in err))
    assert max(err) < 0.02, (w_, err)

# %% [markdown]
# ## 5. Where the series stops converging
# The series for $c(1)$ is a power series in $Q_0$. The module's `convergence` evaluates the
# per-order growth factor of its last terms, $\rho \approx Q_0 / R(\Omega)$: below 1 the
# truncated series converges, above 1 it diverges, and no number of extra orders will help.
# Divergence sets in first near the primary resonance (and, more weakly, near $\Omega = 1/2$):

# %%
Om_map = np.linspace(0.2, 2.0, 181)
Q_map = np.linspace(0.01, 0.4, 80)
rho = mod.convergence(Om_map[None, :], Q0=Q_map[:, None], **p)
fig, ax, _ = vp.convergence_map(Om_map, Q_map, rho, xlabel=r"$\Omega$ (rad/s)", ylabel="$Q_0$",
                                title="convergence indicator of $c(1)$, orders 7 and 9")

# %% [markdown]
# Past $\rho = 1$ the truncated series is meaningless: at resonance with $Q_0 = 0.2$ it is off
# by an order of magnitude, while the simulation is an ordinary periodic response.

# %%
w_bad, Q_bad = 1.0, 0.2
r = simulate(ode, p, w_bad, Q_bad, harmonics=3)
series_amp = float(mod.amplitude(w_bad, Q0=Q_bad, **p))
rho_bad = float(mod.convergence(w_bad, Q0=Q_bad, **p))
print(f"rho = {rho_bad:.2f}: series amplitude {series_amp:.3g}, simulation {r.amplitude:.3g}")
assert rho_bad > 1 and abs(series_amp / r.amplitude - 1) > 0.5

# %% [markdown]
# ## 6. The bend and the multi-valued region: harmonic balance
# Single-harmonic balance (`volterra_sym.balance`, derived with sympy) gives *every* periodic
# solution and its stability, including the hardening bend and the bistable region where the
# Volterra series, a single-valued function of the input, cannot follow. It needs odd
# nonlinearities (a bias-free single harmonic cannot balance $b y^2$):

# %%
from volterra_sym.balance import HarmonicBalance

try:
    HarmonicBalance(ode)
except vs.VolterraError as exc:
    print("HarmonicBalance(ode):", exc)

# %% [markdown]
# So we look at the symmetric part, $b = 0$ (the Duffing oscillator): the same in-memory module
# evaluates it, with `b=0`. Harmonic balance: stable solid, unstable dashed; Volterra series:
# dotted, faint where $\rho \ge 1$ (crosses mark where divergence starts); circles: simulation.
# The series follows the stable branch at small forcing and gives up before the fold.

# %%
duffing = ode.substitute({b: 0})
hb = HarmonicBalance(duffing)
pd = dict(k=1.0, zeta=0.2, a=0.5)
levels = [0.05, 0.2, 0.45]
Om_hb = np.linspace(0.3, 2.6, 500)
W_chk = np.array([0.6, 1.0, 2.2])
sim_hb = {Q: (W_chk, np.array([simulate(duffing, pd, w_, Q).amplitude for w_ in W_chk])) for Q in levels[::2]}
fig, ax = vp.amplitude_response(
    Om_hb, levels,
    volterra=lambda W, Q: mod.amplitude(W, Q0=Q, b=0.0, **pd),
    convergence=lambda W, Q: mod.convergence(W, Q0=Q, b=0.0, **pd),
    balance=hb, params=pd, simulation=sim_hb,
    volterra_label=f"Volterra series, order {mod.MAX_ORDER}",
)
ax.set_title(r"Duffing ($b = 0$): hardening bend, bistable region")
bistable = hb.bistable(Om_hb, levels[-1], **pd)
print(f"Q0 = {levels[-1]}: bistable for Omega in [{Om_hb[bistable].min():.2f}, {Om_hb[bistable].max():.2f}]")
