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
# # Beyond the paper: a chain of compliant joints
#
# The paper's conclusion names its next step: "a chain of joints, as in the robotic fish". This
# notebook builds that chain from the paper's joint and studies it with the library's **systems**
# path (issue 12): two joints through the generated module `volterra_sym.generated.joint_chain`,
# three through the system harmonic program evaluated numerically. Every number is checked against
# converged simulations of the chain with the **exact** torque (Eq. Torque), cached in
# `paper/data/chain_reference.npz` by `python -m paper.chain.references`.
#
# Pieces used (`paper/chain/`): `model` (the equations), `exact` (exact-torque simulation),
# `series` (the Volterra series on grids), `maxima` (line of maxima), `references` (the cache).
# The same study at full size is the section "Beyond the paper: a chain of compliant joints" of
# `make paper`.

# %%
# %matplotlib inline
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import display
from matplotlib.colors import LogNorm

sys.path.insert(0, str(Path.cwd().parent))  # the repository root, where paper/ lives

from volterra_sym.generated import joint_chain

from paper import joint
from paper.chain import maxima, model, references, series

TABLE = joint.TABLE
BOUNDS = references.BOUNDS

# %% [markdown]
# ## 1. The chain's equations
# Link 1 hangs from a fixed base by joint 1, link 2 from link 1 by joint 2; each joint is the
# paper's spring with its own tension $F_i$, deflection $\theta_i$. The links are uniform rods with
# the paper's inertia $I$ about their proximal joint; fluid damping $\zeta I$ acts on each link's
# absolute rotation $\phi_i = \theta_1 + \dots + \theta_i$; the forcing torque $I\,Q_0 \sin\Omega t$
# acts on the distal link. Per unit inertia,
# $\tilde M \ddot\theta + \zeta C \dot\theta + \tau(\theta_i, F_i)/I = b\,\Gamma$, with the
# small-angle (straight-chain) mass matrix: the $\cos\theta$ variation of the coupling inertia and
# the centripetal and Coriolis torques are neglected (cubic terms, named in `paper/chain/model.py`).

# %%
for n in (2, 3):
    display(sp.Eq(sp.MatrixSymbol(r"\tilde{M}_%d" % n, n, n), model.mass_matrix(n), evaluate=False),
            sp.Eq(sp.MatrixSymbol("C_%d" % n, n, n), model.damping_matrix(n), evaluate=False))

# %% [markdown]
# The Duffing-like model is the library's Taylor expansion of the exact equations
# (`PolynomialSystem(..., taylor=3)`): each torque becomes $k(F_i)\theta_i + a(F_i)\theta_i^3$, the
# paper's coefficients per joint. Written in $k_i, a_i$ it is the system the module is generated from:

# %%
chain2 = model.duffing_system(2)
print(chain2.summary())
taylor = model.taylor_system(2, 3).polynomial_equations
subs = model.polynomial_substitutions(2, 3)
assert all(sp.simplify(a - b.subs(subs)) == 0 for a, b in zip(taylor, chain2.polynomial_equations))
print("taylor=3 expansion of the exact chain == Duffing-like chain at the paper's k(F), a(F)")

# %% [markdown]
# ## 2. Two joints: the generated module against the exact chain
# `joint_chain.amplitude(Omega, F1, F2, ...)` returns both joints stacked (`output=None`), or one
# (`output="theta2"`). At the cached check points, the order-7 series and the simulated exact chain:

# %%
g = references.load("equal")
amp7 = joint_chain.amplitude(g.Omega, g.F[:, 0], g.F[:, 1], order=7)
rho = series.convergence((g.F[:, 0], g.F[:, 1]), g.Omega)
for k in range(len(g.Omega)):
    print(f"F = {g.F[k, 0]:5.3f} N, {g.Omega[k] / (2 * np.pi):.2f} Hz:  exact {g.amplitude[k]}  "
          f"series {amp7[:, k]}  rel. diff {np.abs(amp7[:, k] / g.amplitude[k] - 1)}  rho {rho[1, k]:.2f}")

# %% [markdown]
# Where the convergence indicator $\rho$ (largest root ratio of $|c_n(1)|$, orders 11..21, as for
# the paper's joint) is below 1 the series matches the exact chain to $10^{-4}$; at
# $F = 0.01$ N, 1.5 Hz, $\rho > 1$ and it is off by several per cent.
#
# ## 3. Maps
# Over $(F_1, F_2)$ at the paper's 1.5 Hz, both joints; hatched: $\rho \geq 1$.

# %%
F = np.geomspace(*BOUNDS, 60)
amp, rho = series.amplitude_and_convergence((F[:, None], F[None, :]), 2 * np.pi * 1.5)
fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
for j, ax in enumerate(axes):
    mesh = ax.pcolormesh(F, F, amp[j], norm=LogNorm(), shading="auto")
    ax.contourf(F, F, rho[j], [1, np.inf], colors="none", hatches=["//"])
    ax.contour(F, F, rho[j], [1], colors="r")
    ax.set(xscale="log", yscale="log", xlabel="$F_2$ (N)", ylabel="$F_1$ (N)", title=f"joint {j + 1}, 1.5 Hz")
    fig.colorbar(mesh, ax=ax, label="amplitude (rad)")
plt.show()

# %% [markdown]
# With equal tensions over $(F, \Omega)$: the series diverges in the low-frequency, low-tension
# corner, as for one joint, but over a larger part of the map.

# %%
f_hz = np.linspace(0.05, 3.0, 60)
amp_e, rho_e = series.amplitude_and_convergence((F[None, :], F[None, :]), 2 * np.pi * f_hz[:, None])
fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
for j, ax in enumerate(axes):
    mesh = ax.pcolormesh(F, f_hz, np.where(rho_e[j] < 1, amp_e[j], np.nan), norm=LogNorm(), shading="auto")
    ax.contour(F, f_hz, rho_e[j], [1], colors="r")
    ax.set(xscale="log", xlabel="$F_1 = F_2 = F$ (N)", ylabel=r"$\Omega/2\pi$ (Hz)",
           title=f"joint {j + 1} (blank: $\\rho \\geq 1$)")
    fig.colorbar(mesh, ax=ax, label="amplitude (rad)")
plt.show()

# %% [markdown]
# ## 4. The line of maxima
# At each frequency, the tensions $(F_1, F_2)$ in the box that maximise the distal joint's
# amplitude (a zooming grid in $\log F$, all frequencies at once). Where the series converges the
# proximal tension goes to the lowest of the box and $F_2^*$ follows the resonance of the chain
# with a free proximal joint, $\Omega^2 = k_2 (\tilde M^{-1})_{22}$.

# %%
Om = 2 * np.pi * np.linspace(1.6, 3.0, 15)
line = maxima.line_of_maxima(references.distal_objective, Om, BOUNDS)
Minv22 = float(model.mass_matrix(2).inv()[1, 1])
F2_lin = Om**2 * TABLE.eps * TABLE.I / (TABLE.rd * Minv22)
fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
ax.plot(Om / (2 * np.pi), line.F[:, 1], "o-", label="$F_2^*$ (distal)")
ax.plot(Om / (2 * np.pi), line.F[:, 0], "s-", label="$F_1^*$ (proximal)")
ax.plot(Om / (2 * np.pi), F2_lin, "k:", label=r"$F_2$ of $\Omega^2 = k_2 (\tilde M^{-1})_{22}$")
lc = references.load("line")
centres = [np.flatnonzero(lc.Omega == w)[0] for w in dict.fromkeys(lc.Omega.tolist())]
ax.plot(lc.Omega[centres] / (2 * np.pi), lc.F[centres, 1], "k+", ms=12, mew=2, label="checked by simulation")
ax.set(yscale="log", xlabel=r"$\Omega/2\pi$ (Hz)", ylabel="tension (N)")
ax.legend()
plt.show()
print("F1* at the lower bound everywhere:", bool(np.all(line.at_bound[:, 0])))

# %% [markdown]
# ## 5. Three joints, through the system program
# Three joints are not generated; `paper.chain.series` interprets the library's system harmonic
# program of the three-joint chain numerically (any number of joints). Against the cached exact
# three-joint simulations:

# %%
g3 = references.load("three")
amp3 = series.amplitude(tuple(g3.F.T), g3.Omega, 21)
rho3 = series.convergence(tuple(g3.F.T), g3.Omega)
for k in range(len(g3.Omega)):
    print(f"F = {g3.F[k]} N, {g3.Omega[k] / (2 * np.pi):.1f} Hz: rel. diff {np.abs(amp3[:, k] / g3.amplitude[k] - 1)}, "
          f"rho {rho3[:, k].max():.2f}")

# %% [markdown]
# Equal tensions over frequency: the three joints' amplitudes, and the distal joint's against the
# two-joint chain's. The longer chain has three modes; the distal joint, carried by two links, moves more.

# %%
Fe = 0.05
f3 = np.linspace(0.3, 3.0, 120)
a3, r3 = series.amplitude_and_convergence((Fe, Fe, Fe), 2 * np.pi * f3)
a2 = joint_chain.amplitude(2 * np.pi * f3, Fe, Fe, order=7)
fig, ax = plt.subplots(figsize=(6.4, 4), layout="constrained")
for j in range(3):
    ax.plot(f3, np.where(r3[j] < 1, a3[j], np.nan), label=f"three joints: joint {j + 1}")
ax.plot(f3, a2[1], "k--", label="two joints: distal joint")
ax.set(yscale="log", xlabel=r"$\Omega/2\pi$ (Hz)", ylabel="amplitude (rad)",
       title=f"$F_i = {Fe}$ N (gaps: $\\rho \\geq 1$)")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# And the line of maxima of the three-joint chain's distal joint at a few frequencies, over the
# three tensions. It jumps between two regimes of nearly equal amplitude: stiff proximal joints (the
# distal joint swings on an almost fixed base) at the lower frequencies, soft ones (the free chain,
# as for two joints) at the higher; the maximum over the box is not a smooth curve.

# %%
Om3 = 2 * np.pi * np.array([2.0, 2.25, 2.5, 2.75, 3.0])
line3 = maxima.line_of_maxima(lambda F1, F2, F3, W: series.amplitude((F1, F2, F3), W, 7)[2], Om3, BOUNDS, n=3,
                              grid=12)
for w, F3s, v in zip(Om3, line3.F, line3.value):
    print(f"{w / (2 * np.pi):.1f} Hz: (F1*, F2*, F3*) = {np.round(F3s, 5)} N, distal amplitude {v:.4f} rad")
