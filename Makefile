# The two commands of the README: `make run` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
JAWPORT := $(VENV)/bin/jawport
OUT ?= out

.PHONY: run test test-slow lint faults fuzz sweep fmi-tools results-table clean

# The editable install's informational notice from setuptools is no warning: it is kept off the terminal.
$(VENV)/.installed: pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	PYTHONWARNINGS=ignore::UserWarning $(PY) -m pip install --quiet -e '.[test]'
	touch $@

run: $(VENV)/.installed
	$(JAWPORT) convert --force -o $(OUT)
	$(JAWPORT) fmu build $(OUT) --force -o $(OUT)/hannam2008.fmu
	$(JAWPORT) report --force -o $(OUT)/report

test: $(VENV)/.installed
	$(PY) -m pytest -q -m "not slow" -n 2 --dist loadscope

test-slow: $(VENV)/.installed
	$(PY) -m pytest -q -m slow -n 2 --dist loadscope

# ruff on everything; mypy through a link tree of the installed layout (scripts/link_tree.py), so that
# it resolves every jawport.* import: strict on the API and the neutral model, the default checks on
# the rest (pyproject.toml's [tool.mypy]).
lint: $(VENV)/.installed
	$(PY) -m ruff check .
	$(PY) scripts/link_tree.py build/typing
	cd build/typing && MYPYPATH=. $(CURDIR)/$(PY) -m mypy --config-file $(CURDIR)/pyproject.toml \
		--cache-dir $(CURDIR)/build/mypy-cache -p jawport

# The kill-at-random suite at 200 seeded runs per command (make test-slow runs 100): SIGKILL, SIGTERM
# and SIGINT at random points of convert, simulate, fmu build, report and sweep (about 30 min).
faults: $(VENV)/.installed
	JAWPORT_FAULT_RUNS=200 $(PY) -m pytest -q -p no:cacheprovider tests/test_faults.py -m slow -k killed_at_random -s

# 10,000 mutated files per reader (make test runs 50); the counts go to $(OUT)/fuzz/summary.json.
FUZZ_EXAMPLES ?= 10000
fuzz: $(VENV)/.installed
	JAWPORT_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) JAWPORT_FUZZ_SUMMARY=$(OUT)/fuzz/summary.json \
		$(PY) -m pytest -q -p no:cacheprovider tests/test_fuzz_readers.py
	$(PY) scripts/fuzz_summary.py $(OUT)/fuzz/summary.json

# The shipped gape example (1000-sample Morris screening on the FMU engine) on a LocalCluster of 2
# workers, 10 samples per dask task (an FMU sample takes milliseconds), and its report section;
# `jawport sweep` prints its times.
sweep: $(VENV)/.installed
	$(JAWPORT) sweep --example gape -o $(OUT)/sweep --workers 2 --batch 10
	$(JAWPORT) report --only sweep --sweep $(OUT)/sweep -o $(OUT)/sweep/report --no-progress --force

# The FMUs in the FMI tools that are on neither PyPI nor Debian (build them from their sources):
# the cross-check package with the FMI Compliance Checker's logs, and the runs in fmusim.
# make fmi-tools FMUCHECK=/path/to/fmuCheck FMUSIM=/path/to/fmusim
fmi-tools: $(VENV)/.installed
	$(JAWPORT) fmu crosscheck $(OUT)/crosscheck --checker $(FMUCHECK) --force
	$(PY) benchmarks/fmusim_runs.py --fmusim $(FMUSIM)

# The README's table and pictures: from make run's report and conversion.
results-table: $(VENV)/.installed
	$(PY) scripts/results_table.py $(OUT)/report/report.json --readme README.md
	$(PY) scripts/readme_figures.py $(OUT)/report/report.json -o docs/images
	$(PY) scripts/model_pictures.py $(OUT) -o docs/images/model.png

clean:
	rm -rf $(OUT) build *.egg-info
