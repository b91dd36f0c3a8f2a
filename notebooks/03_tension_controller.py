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
# # Beyond the paper: a tension controller for the compliant joint
#
# The paper ends with a proposal: for a forcing whose frequency varies slowly, adjust the spring's
# pre-tension $F$ so that the joint stays on the *line of maxima* and takes as much energy from the
# forcing as it can; "with the results herein the adjustment could be done by direct calculations",
# and adaptive frequency oscillators (AFO) could be checked against them. This notebook walks
# through `paper/controller/`, which builds that controller and tests it on the **exact** torque
# (Eq. Torque), not on the Duffing model it was designed with:
#
# 1. the schedule $F^*(\Omega)$ from the generated Volterra and harmonic-balance evaluators, with its validity;
# 2. its check against steady simulations of the exact torque;
# 3. two frequency estimators, an AFO and zero crossings;
# 4. a closed-loop run under a chirp, against extremum seeking and fixed tensions.
#
# The full study (all sweep rates, both scenario kinds) is `python -m paper.controller.study`.

# %%
import sys
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import Image, display

sys.path.insert(0, str(Path.cwd().parent))  # the repository root, where paper/ lives

from paper.controller import figures as FIG
from paper.controller.closed_loop import Scenario, run_scenario
from paper.controller.estimators import AdaptiveFrequencyOscillator, ZeroCrossing, settling
from paper.controller.optimum import amplitude_history, exact_optimum, power_bound, score
from paper.controller.plant import Actuator
from paper.controller.schedule import build_schedule

OUT = Path(tempfile.mkdtemp(prefix="controller_nb_"))  # figures are written here, then shown

# %% [markdown]
# ## 1. The schedule
# For each frequency, the tension maximising the mean transferred power $P = -I Q_0 \Omega\,\mathrm{Re}\,c(1)$
# (and separately the amplitude $2|c(1)|$). The Volterra series is used where its convergence
# indicator $\rho < 0.5$, harmonic balance where the cubic torque is still accurate at the predicted
# amplitude; every grid frequency carries which one holds. Below about 1 Hz the optimum is the
# lowest tension: the joint is so damped that there is no interior resonance.

# %%
sch = build_schedule((0.05, 3.0), 30)
for f in (0.5, 1.2, 1.6, 2.0, 2.8):
    i = int(np.argmin(abs(sch.f_hz - f)))
    print(f"{sch.f_hz[i]:.2f} Hz: F* = {sch.F_power[i]:.4f} N, validity = {sch.validity[i]}, "
          f"rho = {sch.rho[i]:.2f}, at the bound: {sch.at_bound[i]}, stable HB roots <= {sch.n_stable[i]}")
print(f"power on the line: {sch.power[sch.f_hz > 1.1].min():.4e} .. {sch.power[sch.f_hz > 1.1].max():.4e} W; "
      f"bound (I Q0)^2/(2 zeta I) = {power_bound():.4e} W")

# %% [markdown]
# ## 2. Is the scheduled tension the exact-torque optimum?
# Steady simulations of the exact torque on a scan around the scheduled tension, and at
# $F^*(1 \pm 5\,\%)$.

# %%
opt = exact_optimum(np.array([1.2, 1.6, 2.0, 2.4, 2.8]), sch, samples=128)
for j, f in enumerate(opt.f_hz):
    print(f"{f:.1f} Hz: F_sched = {opt.F_sched['power'][j]:.4f}, exact argmax = {opt.F_exact['power'][j]:.4f} N; "
          f"P(F -5%)/P(F) - 1 = {opt.at_minus['power'][j] / opt.at_sched['power'][j] - 1:+.2e}, "
          f"P(F +5%)/P(F) - 1 = {opt.at_plus['power'][j] / opt.at_sched['power'][j] - 1:+.2e}")
display(Image(filename=str(FIG.fig_schedule(OUT / "schedule.png", sch, opt))))

# %% [markdown]
# ## 3. Frequency estimators
# The AFO $\dot\phi = \omega - K e \sin\phi$, $\dot\omega = -\eta e \sin\phi$ with $K = 4$/s and
# $\eta = K^2/8$ (critically damped, time constant 1 s), and the zero-crossing estimate, both fed
# with the measured forcing $e = \sin\varphi(t)$.

# %%
for f in (1.2, 2.8):
    print(f, "Hz  AFO from 2 Hz (settle s, error):", settling(AdaptiveFrequencyOscillator(2 * np.pi * 2.0, 4e-3), f, 30.0),
          " zero crossings:", settling(ZeroCrossing(2 * np.pi * 2.0, 4e-3), f, 30.0))

# %% [markdown]
# ## 4. Closed loop under a chirp
# The exact-torque joint with a first-order tension actuator (2 Hz bandwidth, $0 \le F \le 0.3$ N),
# a 15 s warm-up at 1.2 Hz and a chirp to 2.8 Hz at 0.1 Hz/s. All controllers run side by side.

# %%
print(f"actuator bandwidth {Actuator().bandwidth_hz:.1f} Hz")
scn = Scenario("chirp", 0.1, (1.2, 2.8), warmup=15.0)
run = run_scenario(scn, sch.f_hz, sch.F_power, (0.02, 0.05, 0.1))
for name, s in score(run, opt).items():
    print(f"{name:>15}: power {s['power_ratio']:.3f}, amplitude {s['amplitude_ratio']:.3f} of the quasi-static optimum")
display(Image(filename=str(FIG.fig_histories(OUT / "histories.png", run, amplitude_history(run), opt))))

# %% [markdown]
# The scheduled controller with the true frequency and with zero crossings stays on the optimum;
# the AFO lags a ramp by $(K/\eta + \tau_{out})\,\dot\Omega$ and loses lock above
# $\dot\Omega = \eta/2$ (0.16 Hz/s); extremum seeking, which knows nothing of the model, is slow.
# The whole study, with the table against sweep rate, is in the `make paper` report.
