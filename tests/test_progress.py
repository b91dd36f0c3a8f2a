"""The progress switch: explicit arguments, the package default, the environment, no tqdm."""

from __future__ import annotations

import io
import warnings

import pytest

from volterra_sym import _progress as pg
from volterra_sym._progress import ProgressWarning, progress_bar, progress_iter
from volterra_sym.errors import ProgressError

NullBar = pg._NullBar

tqdm_auto = pytest.importorskip("tqdm.auto")


@pytest.fixture(autouse=True)
def _clean_default(monkeypatch):
    """Each test starts from an unset default and no environment variable."""
    monkeypatch.setattr(pg, "_default", pg._UNSET)
    monkeypatch.setattr(pg, "_warned", False)
    monkeypatch.delenv(pg.ENV_VAR, raising=False)


def _run(progress, n=5, **kw):
    buf = io.StringIO()
    with progress_bar(total=n, desc="work", progress=progress, file=buf, **kw) as bar:
        for _ in range(n):
            bar.update()
    return bar, buf.getvalue()


def test_explicit_true_shows_a_bar_at_once():
    bar, text = _run(True)
    assert isinstance(bar, tqdm_auto.tqdm)
    assert "work" in text and "5/5" in text


def test_explicit_false_prints_nothing_whatever_the_default(capsys):
    pg.set_progress(True)
    bar, text = _run(False)
    assert isinstance(bar, NullBar) and bar.n == 5 and text == ""
    assert list(progress_iter(range(4), desc="x", progress=False)) == [0, 1, 2, 3]
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""


def test_auto_default_waits_so_quick_work_prints_nothing():
    assert pg.get_progress() == "auto"
    bar, text = _run(None)
    assert isinstance(bar, tqdm_auto.tqdm) and bar.delay == pg.AUTO_DELAY
    assert text == ""  # finished before the delay
    bar, text = _run(None, delay=0)  # the caller may override the delay
    assert "work:" in text and not bar.leave  # an automatic bar clears itself when done


@pytest.mark.parametrize("value, expected", [("0", False), ("off", False), ("No", False), ("1", True),
                                             ("ON", True), ("yes", True), ("auto", "auto"), ("", "auto")])
def test_environment_variable(monkeypatch, value, expected):
    monkeypatch.setenv(pg.ENV_VAR, value)
    assert pg.get_progress() == expected


def test_environment_off_silences_default_call_sites(monkeypatch):
    monkeypatch.setenv(pg.ENV_VAR, "off")
    bar, text = _run(None)
    assert isinstance(bar, NullBar) and text == ""
    bar, text = _run(True)  # an explicit request still wins
    assert "5/5" in text


def test_set_progress_overrides_the_environment_and_context_restores(monkeypatch):
    monkeypatch.setenv(pg.ENV_VAR, "off")
    with pg.progress_setting("on"):
        assert pg.get_progress() is True
        assert "5/5" in _run(None)[1]
        with pg.progress_setting(False):
            assert pg.get_progress() is False
        assert pg.get_progress() is True
    assert pg.get_progress() is False  # back to the environment
    pg.set_progress(None)
    assert pg.get_progress() == "auto"


def test_bad_settings_are_errors(monkeypatch):
    with pytest.raises(ProgressError, match=r"`value` must be True, False, None/'auto', 'on' or 'off' .*; got 'loud'"):
        pg.set_progress("loud")
    with pytest.raises(ProgressError, match=r"`progress` must be True, False, None/'auto', 'on' or 'off' .*; got 2"):
        progress_bar(total=1, progress=2)
    monkeypatch.setenv(pg.ENV_VAR, "sometimes")
    with pytest.raises(ProgressError, match=r"the environment variable VOLTERRA_SYM_PROGRESS must be .*; got 'sometimes'"):
        progress_bar(total=1)


def test_missing_tqdm_is_silent_unless_requested(monkeypatch):
    monkeypatch.setattr(pg, "_tqdm", lambda: None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails the test
        bar, text = _run(None)
    assert isinstance(bar, NullBar) and text == ""
    with pytest.warns(ProgressWarning, match=r"tqdm is not installed: pip install 'volterra-sym\[progress\]'"):
        bar, text = _run(True)
    assert isinstance(bar, NullBar) and bar.n == 5 and text == ""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # reported once per process, not at every bar
        _run(True)
    pg._warned = False
    pg.set_progress("on")  # the default "on" counts as a request
    with pytest.warns(ProgressWarning):
        _run(None)


def test_progress_iter_wraps_and_closes():
    buf = io.StringIO()
    items = list(progress_iter(iter(range(3)), desc="orders", total=3, progress=True, file=buf))
    assert items == [0, 1, 2]
    assert "orders" in buf.getvalue() and "3/3" in buf.getvalue()


def test_null_bar_interface():
    bar = NullBar([1, 2])
    assert list(bar) == [1, 2] and bar.total is None
    bar.update(3)
    bar.close()
    assert bar.n == 3 and list(NullBar()) == []
    assert progress_bar([1, 2, 3], progress=False).total == 3


def test_exports_are_what_the_package_uses():
    assert sorted(pg.__all__) == ["ProgressWarning", "get_progress", "progress_bar", "progress_iter",
                                  "progress_setting", "set_progress"]
    import volterra_sym

    assert volterra_sym.set_progress is pg.set_progress
