# Each target sets itself up on a fresh machine: it creates .venv and installs pfaffian into it.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench kernels lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/pfaffian compare scenarios/paper.toml --out results/paper

test: $(STAMP)
	$(PY) -m ruff check src tests benchmarks examples
	$(PY) -m pytest -q -n auto --dist loadfile

bench: $(STAMP)
	$(PY) benchmarks/run.py

# the shipped vehicles' generated kernel source (src/pfaffian/models/kernels), after an edit
# of the derivation, the models or the closed loop (tests/experiments/test_shipped_kernels.py)
kernels: $(STAMP)
	$(PY) -c "from pfaffian.experiments.shipped_kernels import write_shipped_kernels as w; w()"

TEMPLATES := $(wildcard src/pfaffian/*/*.py.tmpl)

lint: $(STAMP)
	$(PY) -m ruff check src tests benchmarks examples
	$(PY) -m ruff format --check src tests benchmarks examples
	$(PY) -m mypy
	for t in $(TEMPLATES); do $(PY) -m mypy $$t || exit 1; done

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
