# supertwist: `make demo` and `make test` build everything they need from nothing.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= results/paper
# updates of each full `supertwist latency` run of `make bench` (1e6: about 17 minutes each)
LATENCY_CALLS ?= 1000000

.PHONY: all venv demo test lint docs format bench clean

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/supertwist check-model urdf/paper_2dof.urdf --against paper --samples 100
	$(VENV)/bin/supertwist run paper --out $(OUT)
	$(VENV)/bin/supertwist view $(OUT) --html $(OUT)/playback.html
	@echo
	@echo "figures:  $(abspath $(OUT))/figures/fig01..fig10*.png"
	@echo "metrics:  $(abspath $(OUT))/metrics.json"
	@echo "playback: file://$(abspath $(OUT))/playback.html  (or serve it: $(VENV)/bin/supertwist view $(OUT))"

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks examples docs/conf.py
	$(VENV)/bin/ruff format --check src tests benchmarks examples docs/conf.py
	$(VENV)/bin/mypy src

docs: $(STAMP)
	$(VENV)/bin/sphinx-build -W --keep-going -b html docs docs/_build/html
	@echo "docs: file://$(abspath docs/_build/html/index.html)"

test: lint docs
	$(VENV)/bin/pytest -q

format: $(STAMP)
	$(VENV)/bin/ruff format src tests benchmarks examples docs/conf.py
	$(VENV)/bin/ruff check --fix src tests benchmarks examples docs/conf.py

bench: $(STAMP)
	$(PY) benchmarks/run_benchmarks.py
	$(PY) benchmarks/sweep_benchmark.py
	$(PY) benchmarks/startup_benchmark.py
	$(PY) benchmarks/estimation_benchmark.py
	$(PY) benchmarks/latency_benchmark.py --calls $(LATENCY_CALLS)
	$(PY) benchmarks/adaptive_benchmark.py

clean:
	rm -rf $(VENV) results .pytest_cache .ruff_cache .mypy_cache docs/_build docs/api
