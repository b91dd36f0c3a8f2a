"""Cached simulations that check the balance map: exact torque and Duffing model, started on branches.

Run ``python -m paper.balance_map.simulations`` (from the project root) to remake
``paper/data/balance_map_sims.npz`` (about a minute on two cores); the study and
``tests/test_balance_map.py`` read the cache. Three sets, all with
:func:`volterra_sym.simulate_second_order` (method ``"converged"``: DOP853 at ``rtol`` 1e-10,
integrated until the residual transient is below 1e-10, first harmonics by projection):

* the check points (:data:`CHECK_POINTS`): at each, a simulation from rest and one started on
  every multi-harmonic-balance solution (its state at ``t = 0``), for the exact torque
  (:func:`paper.joint.exact_restoring`) and the Duffing model (:func:`paper.joint.duffing_restoring`);
* the validity grid (:data:`GRID_F`, :data:`GRID_HZ`): both models from rest;
* frequency sweeps up and down (:data:`SWEEP`): each point started from the last one's state.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np

from volterra_sym import simulate_second_order, sweep
from volterra_sym.errors import SimulationError, VolterraError

from paper import joint

from .curves import trace_tension

__all__ = ["FORCINGS", "CHECK_POINTS", "GRID_F", "GRID_HZ", "SWEEP", "CACHE", "sim_specs", "simulate", "make_cache",
           "load_cache"]

#: The Table's forcing and ten times it (``Q0 I`` = 1e-3 N m): the strong forcing has a bistable zone.
FORCINGS = {"table": joint.TABLE, "strong": replace(joint.TABLE, Q0_I=10 * joint.TABLE.Q0_I)}
#: Frequency range of each forcing's maps (Hz): the paper's; the strong one reaches past its bistable zone.
F_RANGE_HZ = {"table": (0.02, 3.0), "strong": (0.02, 4.0)}
#: ``(forcing, F (N), Omega/2pi (Hz))``: divergent zone, resonance, far field; two bistable points.
CHECK_POINTS = (("table", 0.002, 0.2), ("table", 0.005, 0.5), ("table", 0.03, 1.5), ("table", 0.2, 2.5),
                ("strong", 0.002, 2.9), ("strong", 0.042, 3.13), ("strong", 0.1, 1.0))
#: The validity grid (tensions, N): 8 of the maps' tensions.
GRID_F = tuple(np.linspace(2e-3, 0.3, 8))
#: The validity grid's frequencies per forcing (Hz).
GRID_HZ = {name: tuple(np.linspace(0.1, hi, 8)) for name, (_, hi) in F_RANGE_HZ.items()}
#: Sweeps: forcing, tension, frequencies (Hz), up then down.
SWEEP = {"forcing": "strong", "F": 0.002, "f_hz": tuple(np.round(np.arange(2.4, 3.1001, 0.01), 6))}
MODELS = ("exact", "duffing")
CACHE = Path(__file__).resolve().parents[1] / "data" / "balance_map_sims.npz"
HARMONICS = 7


def _restoring(model: str, F: float, params: joint.JointParameters):
    if model not in MODELS:
        raise VolterraError(f"`model` must be 'exact' or 'duffing'; got {model!r}")
    law = joint.exact_restoring if model == "exact" else joint.duffing_restoring
    return partial(law, F=float(F), params=params)


def simulate(spec: tuple) -> np.ndarray:
    """``(forcing, model, F, f_hz, y0, v0) -> [amplitude, Re c1, Im c1, |c3|, ok, periods]`` (converged)."""
    forcing, model, F, f_hz, y0, v0 = spec
    p = FORCINGS[forcing]
    r = simulate_second_order(_restoring(model, F, p), 2 * np.pi * f_hz, p.Q0, decay_rate=p.zeta / 2,
                              harmonics=HARMONICS, x0=(y0, v0))
    if not r.ok:
        return np.array([np.nan, np.nan, np.nan, np.nan, 0.0, r.periods])
    return np.array([r.amplitude, r.c[1].real, r.c[1].imag, abs(r.c[3]), 1.0, r.periods])


def _state(c: np.ndarray, Omega: float) -> tuple[float, float]:
    m = np.arange(len(c))
    return float(c[0].real + 2 * np.sum(c[1:].real)), float(2 * np.sum((1j * m[1:] * Omega * c[1:]).real))


def sweep_chain(key: tuple[str, str]) -> np.ndarray:
    """One frequency sweep (``model``, ``"up"`` or ``"down"``): amplitudes, each run started where the last ended."""
    model, direction = key
    p = FORCINGS[SWEEP["forcing"]]
    f = np.array(SWEEP["f_hz"])[:: 1 if direction == "up" else -1]
    x0, out = (0.0, 0.0), []
    for fz in f:
        W = 2 * np.pi * fz
        r = simulate_second_order(_restoring(model, SWEEP["F"], p), W, p.Q0, decay_rate=p.zeta / 2,
                                  harmonics=HARMONICS, x0=x0)
        if not r.ok:
            raise SimulationError(f"sweep {key} failed at {fz} Hz: {r.reason}")
        out.append(r.amplitude)
        # the window is whole periods, so c(m) is the state's phase at t = 0 of the next run
        x0 = _state(np.asarray(r.c), W)
    return np.array(out)[:: 1 if direction == "up" else -1]


def sim_specs() -> tuple[list[tuple], list[str]]:
    """Every simulation of the check points and the grid, with a label each (the starting state)."""
    specs, labels = [], []
    for forcing, F, fz in CHECK_POINTS:
        c = trace_tension(F, (fz,), params=FORCINGS[forcing], f_range_hz=F_RANGE_HZ[forcing])
        starts = [("rest", (0.0, 0.0))]
        for j in np.flatnonzero(np.isfinite(c.probe_amplitude[0])):
            kind = "stable" if c.probe_stable[0, j] else "unstable"
            starts.append((f"{kind} {j}", tuple(c.probe_state[0, j])))
        for model in MODELS:
            for label, (y0, v0) in starts:
                specs.append((forcing, model, float(F), float(fz), y0, v0))
                labels.append(f"check|{label}")
    for forcing, f_hz in GRID_HZ.items():
        for model in MODELS:
            for F in GRID_F:
                for fz in f_hz:
                    specs.append((forcing, model, float(F), float(fz), 0.0, 0.0))
                    labels.append("grid|rest")
    return specs, labels


def make_cache(path: Path = CACHE, executor=None) -> Path:
    """Run every simulation (through :func:`volterra_sym.sweep`) and write the cache."""
    specs, labels = sim_specs()
    res = sweep(simulate, specs, executor=executor, progress=False, chunksize=4, desc="balance-map simulations")
    res.raise_failures()
    chains = [(m, d) for m in MODELS for d in ("up", "down")]
    sw = sweep(sweep_chain, chains, executor=executor, progress=False, chunksize=1)
    sw.raise_failures()
    spec = np.array([(s[0], s[1]) for s in specs], dtype="U8")
    num = np.array([s[2:] for s in specs], dtype=float)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, spec=spec, num=num, labels=np.array(labels), out=np.array(res.results),
                        sweep_f_hz=np.array(SWEEP["f_hz"]), sweep_keys=np.array([f"{m}|{d}" for m, d in chains]),
                        sweep_amp=np.array(sw.results), elapsed=res.elapsed + sw.elapsed)
    return path


def load_cache(path: Path = CACHE) -> dict:
    """The cached simulations; a clear error if missing or made for other points."""
    if not Path(path).exists():
        raise SimulationError(f"no simulation cache at {path}: run `python -m paper.balance_map.simulations`")
    d = dict(np.load(path))
    want = [(f, m, F, fz) for f, F, fz in CHECK_POINTS for m in MODELS] + \
        [(f, m, F, fz) for f, hz in GRID_HZ.items() for m in MODELS for F in GRID_F for fz in hz]
    have = sorted({(str(s[0]), str(s[1]), float(n[0]), float(n[1])) for s, n in zip(d["spec"], d["num"])})
    if sorted({(f, m, float(F), float(fz)) for f, m, F, fz in want}) != have or \
            not np.array_equal(d["sweep_f_hz"], np.array(SWEEP["f_hz"])):
        raise SimulationError(f"the simulation cache {path} is for other points: run "
                              "`python -m paper.balance_map.simulations` to remake it")
    return d


def main(argv=None) -> int:
    """Command line: ``[--serial] [--out PATH]``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(CACHE))
    ap.add_argument("--serial", action="store_true")
    args = ap.parse_args(argv)
    path = make_cache(Path(args.out), executor="serial" if args.serial else None)
    print(f"wrote {path} ({float(np.load(path)['elapsed']):.1f} s of simulation)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
