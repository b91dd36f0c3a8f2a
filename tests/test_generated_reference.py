"""Every generated function reproduces the snapshot taken before the codegen redesign (issue 10).

``tests/data/generated_reference.npz`` holds every public function of every module in
``generated/`` and ``generated/numba/`` evaluated on a seeded grid, written by
``tests/data/make_generated_reference.py`` before any refactor. The current modules
must return the same arrays to 1e-15 relative (``assert_allclose(rtol=1e-15, atol=0)``),
except ``convergence`` (its indicator is redesigned on purpose, issue 11) and the
compliant joint's harmonic-balance extra (``amplitude_hb*``, rewritten as a generic
extension). The numba modules compile on first call (minutes for everything): the
default run checks ``H1..H3`` and ``harmonic`` at ``MAX_ORDER`` for ``m = 1``; the
full comparison is marked slow.
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"


def _reference_script():
    spec = importlib.util.spec_from_file_location("make_generated_reference", DATA / "make_generated_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


REF = _reference_script()
SNAPSHOT = dict(np.load(DATA / "generated_reference.npz"))
#: the modules the snapshot holds (a derivation added after it, e.g. double_well, has none)
MODULES = [(k, p) for k, p in REF.modules(ROOT) if any(s.startswith(k + "|") for s in SNAPSHOT)]
NUMPY = [(k, p) for k, p in MODULES if k.startswith("numpy/")]
NUMBA = [(k, p) for k, p in MODULES if k.startswith("numba/")]


def _compared(key: str, name: str) -> bool:
    function = name.split("|", 1)[0]
    return function not in REF.EXEMPT and not function.startswith("amplitude_hb")


def _check(key: str, values: dict[str, np.ndarray]) -> int:
    """Compare ``values`` (``{"<function>|<options>": array}``) with the snapshot of module ``key``."""
    checked = 0
    for name, got in values.items():
        if not _compared(key, name):
            continue
        want = SNAPSHOT[f"{key}|{name}"]
        assert got.shape == want.shape and got.dtype == want.dtype, f"{key}|{name}"
        assert_allclose(got, want, rtol=1e-15, atol=0, equal_nan=True, err_msg=f"{key}|{name}")
        checked += 1
    return checked


def _subset(mod, seed: int = 1234) -> dict[str, np.ndarray]:
    """``H1..H3`` and ``harmonic(order=MAX_ORDER)`` per ``m``, on the snapshot's grid (same draws)."""
    rng = np.random.default_rng(seed)
    args = REF.arguments(mod, rng)
    kargs = {n: v for n, v in args.items() if n in mod.KERNEL_ARGUMENTS}
    out = {}
    for n in range(1, min(mod.MAX_ORDER, 3) + 1):
        out[f"H{n}"] = np.asarray(getattr(mod, f"H{n}")(*REF.kernel_points(n, rng), **kargs))
    for m in (1,):  # one compiled body per module in the default run (numba compiles on first call)
        out[f"harmonic|m={m}|order={mod.MAX_ORDER}"] = np.asarray(mod.harmonic(**args, m=m, order=mod.MAX_ORDER))
    return out


def test_snapshot_covers_every_module():
    keys = {k.split("|", 1)[0] for k in SNAPSHOT}
    assert {k for k, _ in NUMPY} <= keys
    assert len(NUMPY) == 4


@pytest.mark.parametrize("key, path", NUMPY, ids=[k for k, _ in NUMPY])
def test_numpy_module_reproduces_snapshot(key, path):
    mod = importlib.import_module(path)
    values = REF.evaluate(mod)
    expected = [n for n in (k.split("|", 1)[1] for k in SNAPSHOT if k.startswith(key + "|")) if _compared(key, n)]
    assert sorted(n for n in values if _compared(key, n)) == sorted(expected)
    assert _check(key, values) == len(expected)


@pytest.mark.parametrize("key, path", NUMBA, ids=[k for k, _ in NUMBA])
def test_numba_module_reproduces_snapshot_subset(key, path):
    mod = importlib.import_module(path)
    assert _check(key, _subset(mod)) >= 4


@pytest.mark.slow
@pytest.mark.parametrize("key, path", NUMBA, ids=[k for k, _ in NUMBA])
def test_numba_module_reproduces_snapshot(key, path):
    mod = importlib.import_module(path)
    values = REF.evaluate(mod)
    expected = [n for n in (k.split("|", 1)[1] for k in SNAPSHOT if k.startswith(key + "|")) if _compared(key, n)]
    assert _check(key, values) == len(expected)
