# volterra_sym -- the two set-up commands are `make derive` and `make test`;
# each creates (or reuses) .venv and installs the project with what it needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.stamp-install
EXTRAS ?= test

.PHONY: venv derive check-generated lint test test-slow paper bench docs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --disable-pip-version-check -e ".[$(EXTRAS)]"
	touch $(STAMP)

venv: $(STAMP)

## derive: run every derivation in derivations/ and (re)write generated/
derive: $(STAMP)
	$(BIN)/python -m volterra_sym derive derivations --out generated --jobs 2

## check-generated: regenerate into a temporary directory and diff against generated/
check-generated: $(STAMP)
	$(BIN)/python -m volterra_sym derive derivations --out generated --check --jobs 2

## lint: ruff (configured in pyproject.toml)
lint: $(STAMP)
	$(BIN)/python -m ruff check src tests paper bench derivations notebooks docs

## test: generated/ is current, the lint passes, then the test suite (slow checks excluded)
test: $(STAMP) check-generated lint
	$(BIN)/python -m pytest -m "not slow" -q -n 2 --dist loadfile

test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow -q

## paper: reproduce every figure and number of the compliant-joint paper under build/paper/
paper: $(STAMP)
	$(BIN)/python -m paper.reproduce --out build/paper

## docs: the documentation site (Sphinx, warnings are errors) into build/docs, its doctests, a link check
$(VENV)/.stamp-docs: $(STAMP)
	$(BIN)/python -m pip install -q --disable-pip-version-check -e ".[test,docs]"
	touch $@

docs: $(VENV)/.stamp-docs
	test -f build/paper/report.md || $(MAKE) paper
	PYTHONPATH=$(CURDIR) $(BIN)/sphinx-build -W --keep-going -q -b html docs build/docs
	PYTHONPATH=$(CURDIR) $(BIN)/sphinx-build -W --keep-going -q -b doctest docs build/docs-doctest
	$(BIN)/python docs/_tools/check_links.py build/docs

## bench: benchmarks (ratios measured in one run; never timed tests)
bench: $(STAMP)
	PYTHONPATH=. $(BIN)/python -m bench.run_all

clean:
	rm -rf build .pytest_cache
