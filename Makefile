# OpenPortals: every target sets itself up on a fresh machine (Python 3.11, pip, gcc).
PYTHON ?= python3
VENV   := .venv
VENV2  := .venv-np2
PY     := $(VENV)/bin/python
PY2    := $(VENV2)/bin/python

.PHONY: demo test test-core test-np2 bench extension clean

$(VENV)/.installed: requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	touch $@

$(VENV2)/.installed: requirements-np2.txt
	$(PYTHON) -m venv $(VENV2)
	$(PY2) -m pip install --quiet -r requirements-np2.txt
	touch $@

## demo: the main job on a bundled sample, results and a picture in out/demo
demo: $(VENV)/.installed
	$(PY) -m tools.demo --out out/demo

## test: lint, every test on NumPy 1.26 (with bpy), and the core's tests again on NumPy 2
test: $(VENV)/.installed $(VENV2)/.installed
	$(PY) -m ruff check .
	$(PY) -m pytest -q tests
	$(PY2) -m pytest -q tests/core

## bench: every benchmark (installs their own peers): core vs C++/scipy/PoreSpy, voxelizer vs
## trimesh, the paper's claims, the resolution sweep (CSV and charts into docs/)
bench: $(VENV)/.installed
	$(PY) -m pip install --quiet -r bench/requirements.txt
	$(PY) bench/bench_core.py
	$(PY) bench/bench_voxelize.py
	$(PY) bench/claims.py
	$(PY) bench/sweep.py --out docs
	$(PY) bench/regions.py
	$(PY) bench/light_portals_fit.py
	$(PY) bench/light_portals.py
	$(PY) bench/light_portals_chart.py

## extension: one extension zip per platform (with its wheels) in dist/
extension: $(VENV)/.installed
	$(PY) tools/build_extension.py --out dist

clean:
	rm -rf $(VENV) $(VENV2) out dist .pytest_cache
