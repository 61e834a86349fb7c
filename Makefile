# The two commands of the README: `make run` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
JAWPORT := $(VENV)/bin/jawport
OUT ?= out

.PHONY: run test test-slow sweep results-table clean

# The editable install's informational notice from setuptools is no warning: it is kept off the terminal.
$(VENV)/.installed: pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	PYTHONWARNINGS=ignore::UserWarning $(PY) -m pip install --quiet -e '.[test]'
	touch $@

run: $(VENV)/.installed
	$(JAWPORT) convert -o $(OUT)
	$(JAWPORT) fmu build $(OUT) -o $(OUT)/hannam2008.fmu
	$(JAWPORT) report -o $(OUT)/report

test: $(VENV)/.installed
	$(PY) -m pytest -q -m "not slow"

test-slow: $(VENV)/.installed
	$(PY) -m pytest -q -m slow

# The shipped gape example (1000-sample Morris screening on the FMU engine) on a LocalCluster of 2
# workers, 10 samples per dask task (an FMU sample takes milliseconds), and its report section;
# `jawport sweep` prints its times.
sweep: $(VENV)/.installed
	$(JAWPORT) sweep --example gape -o $(OUT)/sweep --workers 2 --batch 10
	$(JAWPORT) report --only sweep --sweep $(OUT)/sweep -o $(OUT)/sweep/report --no-progress

results-table: $(VENV)/.installed
	$(PY) scripts/results_table.py $(OUT)/report/report.json --readme README.md

clean:
	rm -rf $(OUT) build *.egg-info
