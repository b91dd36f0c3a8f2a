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
# # The compliant joint: a guided tour of the paper with volterra_sym
#
# Carbajal, Bayma, Ziegler & Lang model the passive joint of a robot fish as a rotational
# spring: a linear spring (stiffness $K$, pre-tension $F$) between lever arms $r$ and $d$. Its
# restoring torque $\tau(\theta, F)$ is approximated by a cubic (a Duffing oscillator), whose
# amplitude response is computed by harmonic balance and by a Volterra series. This notebook
# walks through those results with small grids; `make paper` regenerates every figure and
# number at full size, with a verdict on each printed equation (`build/paper/report.md`).
#
# Pieces used: `paper.joint` (exact torque, derived Taylor coefficients, $F_*$, $F_3$; the paper's
# package, a client of the library: run the notebook with the project root on the import path),
# `paper.printed` (the paper's formulas as printed), the generated module
# `volterra_sym.generated.compliant_joint` (Volterra series to order 21, harmonic balance,
# convergence indicator, in the physical variables), `volterra_sym.balance` (line of maxima)
# and `volterra_sym.sweep` + `joint.simulate_point` (exact-torque simulations).

# %%
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import display

from volterra_sym import plotting as vp
from volterra_sym import sweep
from volterra_sym.balance import line_of_maxima
from volterra_sym.generated import compliant_joint as cj

from paper import joint, printed

TABLE = joint.TABLE
print(TABLE)

# %% [markdown]
# ## 1. The torque and its Taylor expansion
# The exact torque (paper Eq. Torque), with $\epsilon = d - r$ and $r d$ (the paper's $S$):

# %%
display(sp.Eq(sp.Symbol(r"\tau"), joint.torque_expr()))

# %% [markdown]
# Its Taylor coefficients are *derived* by sympy, not typed in: $\kappa(F)$ (linear) and
# $\alpha(F)$ (cubic). The cubic term vanishes at the tension $F_*$, which the paper prints in
# closed form; the derived and the printed forms agree:

# %%
c = joint.taylor_coefficients(3)
display(sp.Eq(sp.Symbol(r"\kappa"), c[1]), sp.Eq(sp.Symbol(r"\alpha"), c[3]))
display(sp.Eq(sp.Symbol("F_*"), joint.f_star_expr()))
assert sp.simplify(joint.f_star_expr() - printed.f_star_printed()) == 0
F_star = joint.f_star()
F3, theta3 = joint.f_three()
print(f"F_* = {F_star:.4f} N;  F_3 = {F3:.3f} N (paper: 0.590 +- 0.001 N), error angle {theta3:.2f} rad")
print(f"radius of convergence of the torque's Taylor series: {joint.taylor_radius():.3f} rad")

# %% [markdown]
# Torque against angle for $F = (0.5, 0.9, 1, 1.5)\,F_*$: hardening below $F_*$ (the cubic
# coefficient $\alpha > 0$), softening above, nearly linear at $F_*$ (dotted: the linear reference $\kappa(F)\,\theta$).

# %%
theta = np.linspace(-np.pi / 2, np.pi / 2, 401)
fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
for f_rel in (0.5, 0.9, 1.0, 1.5):
    line, = ax.plot(theta, joint.torque(theta, f_rel * F_star), label=f"$F = {f_rel} F_*$")
    ax.plot(theta, joint.taylor_torque(theta, f_rel * F_star, 1), ":", color=line.get_color())
ax.set_xlabel(r"$\theta$ (rad)")
ax.set_ylabel(r"$\tau$ (N m)")
ax.legend()
ax.grid(alpha=0.3)

# %% [markdown]
# ## 2. The Duffing model and its generated evaluators
# Per unit inertia, $\ddot\theta + \zeta\dot\theta + k(F)\theta + a(F)\theta^3 = Q_0\sin\Omega t$
# with $k = \kappa/I$, $a = \alpha/I$. `make derive` turned `derivations/compliant_joint.py`
# into a numpy-only module whose arguments are the physical ones (tension in N, $\Omega$ in
# rad/s, the Table's values as defaults), broadcasting over grids:

# %%
print(cj.EQUATION)
print("arguments:", cj.ARGUMENTS, "| orders up to", cj.MAX_ORDER)
F, Om = 0.1, 2 * np.pi * 1.5
print(f"F = {F} N, 1.5 Hz: Volterra (order 7) {float(cj.amplitude(F, Om)):.6f} rad, "
      f"harmonic balance {float(cj.amplitude_hb(F, Om)):.6f} rad, rho = {float(cj.convergence(F, Om)):.3f}")

# %% [markdown]
# ## 3. The amplitude map, the line of maxima and where the series holds
# Harmonic-balance amplitude over tension and frequency (the paper's map), with the line of
# maxima (for each frequency, the tension that maximises the amplitude: the tension controller
# the paper proposes, found by an optimiser), the boundary $\rho = 1$ of the Volterra series'
# convergence, and cuts at 0.5 and 1.5 Hz comparing harmonic balance with the order-7 series.

# %%
F_grid = np.linspace(2e-3, 0.3, 120)
f_hz = np.linspace(0.05, 3.0, 60)  # steps of 0.05 Hz: rows at 0.5 and 1.5 Hz
Om_grid = 2 * np.pi * f_hz[:, None]
hb = cj.amplitude_hb(F_grid[None, :], Om_grid)
v7 = cj.amplitude(F_grid[None, :], Om_grid, order=7)
rho = cj.convergence(F_grid[None, :], Om_grid)
lom = line_of_maxima(cj.amplitude_hb, 2 * np.pi * np.linspace(0.3, 3.0, 16), (1e-4, 0.6), grid=200)
fig, (ax_map, ax_cut) = vp.amplitude_map(
    F_grid, f_hz, hb, cuts=(0.5, 1.5), overlays={"Volterra order 7": v7},
    lines={"line of maxima": (lom.control, lom.Omega / (2 * np.pi))}, boundary=rho,
    xlabel="tension $F$ (N)", ylabel="frequency (Hz)", zlabel="amplitude (rad)",
    cut_label=lambda f: f"{f:.2f} Hz",
)
ax_cut.set_ylim(1e-3, 1.0)

# %% [markdown]
# The convergence indicator itself: the series diverges at low tension and low frequency
# (the paper's observation at 0.5 Hz, here made quantitative), and converges elsewhere.

# %%
fig, ax, _ = vp.convergence_map(F_grid, f_hz, rho, xlabel="tension $F$ (N)", ylabel="frequency (Hz)",
                                title=r"Volterra series of the joint: $\rho$ from orders 11 and 21")

# %% [markdown]
# ## 4. Checking against simulation of the exact torque
# A few points on the two cuts, simulated with the *exact* torque (no Taylor approximation),
# converged DOP853 + Fourier projection. `sweep` runs them here in this process; pass a
# `dask.distributed.Client` (or leave the default process pool) for large sweeps.

# %%
F_sim = np.array([0.005, 0.02, 0.08, 0.25])
points = [("exact", float(f), 2 * np.pi * fz, "converged") for fz in (0.5, 1.5) for f in F_sim]
res = sweep(joint.simulate_point, points, executor="serial", progress=False)
res.raise_failures()
sim = np.array([r.amplitude for r in res.results]).reshape(2, -1)

F_line = np.geomspace(2e-3, 0.3, 200)
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained", sharey=True)
for ax, fz, s in zip(axes, (0.5, 1.5), sim):
    W = 2 * np.pi * fz
    r_line = cj.convergence(F_line, W)
    ax.loglog(F_line, cj.amplitude_hb(F_line, W), "-", label="harmonic balance")
    ax.loglog(F_line, np.where(r_line < 1, cj.amplitude(F_line, W, order=7), np.nan), "--",
              label=r"Volterra order 7 (where $\rho < 1$)")
    ax.loglog(F_sim, s, "o", mfc="none", ms=8, label="simulation, exact torque")
    ax.set_title(f"{fz} Hz")
    ax.set_xlabel("tension $F$ (N)")
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("amplitude (rad)")
axes[0].legend(fontsize="small")

# %%
print("  f (Hz)   F (N)   simulation   HB rel. diff   Volterra-7 rel. diff   rho")
for fz, row in zip((0.5, 1.5), sim):
    for f, s in zip(F_sim, row):
        W = 2 * np.pi * fz
        d_hb = float(cj.amplitude_hb(f, W)) / s - 1
        d_v = float(cj.amplitude(f, W, order=7)) / s - 1
        print(f"  {fz:5.1f}  {f:7.3f}   {s:.6f}   {d_hb:+11.2e}   {d_v:+14.2e}   {float(cj.convergence(f, W)):8.3f}")
# where the series converges it matches the exact-torque simulation closely
good = [(fz, f, s) for fz, row in zip((0.5, 1.5), sim) for f, s in zip(F_sim, row)
        if cj.convergence(f, 2 * np.pi * fz) < 0.5]
assert good and all(abs(float(cj.amplitude(f, 2 * np.pi * fz, order=21)) / s - 1) < 0.01 for fz, f, s in good)

# %% [markdown]
# ## 5. Stronger forcing: the bend and the bistable region
# At the Table's forcing the joint is strongly damped and single-valued. Raising the forcing
# torque $Q_0 I$ at a low tension ($F = 0.01$ N, hardening: $F < F_*$) bends the resonance to
# higher frequency and opens a bistable region, which harmonic balance resolves (stable solid,
# unstable dashed) and the Volterra series (dotted, faint where $\rho \ge 1$) cannot. At the
# largest forcing the amplitude approaches the radius of the torque's Taylor series
# ($\approx 0.31$ rad), where the Duffing model itself stops describing the joint.

# %%
F_low = 0.01
W = 2 * np.pi * np.linspace(0.05, 4.0, 400)
fig, ax = vp.amplitude_response(
    W, [1e-4, 3e-4, 1e-3],
    volterra=lambda w, q: cj.amplitude(F_low, w, Q0_I=q, order=21),
    convergence=lambda w, q: cj.convergence(F_low, w, Q0_I=q),
    balance=lambda w, q: cj.amplitude_hb_roots(F_low, w, Q0_I=q),
    volterra_label="Volterra series, order 21", level_label=r"$Q_0 I$ (N m)",
    ylabel="amplitude (rad)",
)
ax.set_title(f"F = {F_low} N")
A, stable = cj.amplitude_hb_roots(F_low, W, Q0_I=1e-3)
bi = stable.sum(axis=-1) >= 2
print(f"Q0 I = 1e-3 N m: bistable for Omega/2pi in [{W[bi].min() / (2 * np.pi):.2f}, {W[bi].max() / (2 * np.pi):.2f}] Hz")

# %% [markdown]
# ## 6. The paper's claims
# `make paper` checks every printed claim (Eq. Torque, $\kappa$, $\alpha$, $F_*$, $F_0$, $F_3$,
# Eq. Amplitude, Eq. H1, the recursive relation, the input spectrum, Eq. OutputFT order by order,
# the amplitude rule) and writes `build/paper/report.md` and `checks.json` with a verdict and the
# evidence for each, plus the full-size figures.
