"""How ``make paper`` runs: no progress bars; the balance kernels compiled once, before the workers start."""

from __future__ import annotations

import os

import pytest

from volterra_sym import _progress

from paper import reproduce
from paper.balance_map import study as balance_map_study


@pytest.mark.parametrize("before", [None, "1"])
def test_reproduce_runs_without_bars_and_restores_the_environment(monkeypatch, tmp_path, before):
    if before is None:
        monkeypatch.delenv(reproduce.PROGRESS_ENV, raising=False)
    else:
        monkeypatch.setenv(reproduce.PROGRESS_ENV, before)
    monkeypatch.setattr(_progress, "_default", _progress._UNSET)  # as in a fresh `make paper` process
    seen = {}

    def fake_run(args):
        seen["env"] = os.environ.get(reproduce.PROGRESS_ENV)
        seen["setting"] = _progress.get_progress()
        seen["out"] = args.out
        return 0

    monkeypatch.setattr(reproduce, "_run", fake_run)
    assert reproduce.main(["--out", str(tmp_path), "--quick"]) == 0
    assert seen == {"env": "0", "setting": False, "out": tmp_path}
    assert os.environ.get(reproduce.PROGRESS_ENV) == before


@pytest.mark.parametrize(("executor", "traced"), [(None, 1), ("processes", 1), ("serial", 0), ("threads", 0)])
def test_balance_kernels_are_compiled_before_a_process_pool_starts(monkeypatch, executor, traced):
    calls = []
    monkeypatch.setattr(balance_map_study, "trace_tension", lambda *a, **k: calls.append((a, k)))
    balance_map_study.compile_kernels_here(executor)
    assert len(calls) == traced
