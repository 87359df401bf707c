# OpenPortals: every target sets itself up on a fresh machine (Python 3.11, pip, gcc).
PYTHON ?= python3
VENV   := .venv
VENV2  := .venv-np2
PY     := $(VENV)/bin/python
PY2    := $(VENV2)/bin/python

.PHONY: render demo test test-main test-core test-np2 test-versions test-bpy42 test-bpy45 test-bpy52 setup root bench bench-full extension clean

$(VENV)/.installed: requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	touch $@

$(VENV2)/.installed: requirements-np2.txt
	$(PYTHON) -m venv $(VENV2)
	$(PY2) -m pip install --quiet -r requirements-np2.txt
	touch $@

# Mitsuba 3 for the portal-guided path tracer (docs/rendering.md): requirements-render.txt in .venv,
# and LLVM 19 for Dr.Jit's CPU back end (Debian's libllvm19; 14 and 15 abort). Quick when present.
LLVM19 = ls /usr/lib/*/libLLVM.so.19* /usr/lib/*/libLLVM-19.so* /usr/lib64/libLLVM*19* >/dev/null 2>&1
APT    = DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=900
$(VENV)/.render-installed: requirements-render.txt $(VENV)/.installed
	@if ! $(LLVM19); then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    $(APT) install -y --no-install-recommends libllvm19 || \
	    { $(APT) update && $(APT) install -y --no-install-recommends libllvm19; }; \
	  else echo "render: no LLVM 19 (apt-get install libllvm19): the render tests will skip"; fi; fi
	$(PY) -m pip install --quiet -r requirements-render.txt
	touch $@

## render: Mitsuba 3 and LLVM 19 (what tests/render and bench/render_portals.py need)
render: $(VENV)/.render-installed

# The version matrix (docs/versions.md): bpy 4.2 LTS and 4.5 LTS on Python 3.11, one venv each;
# bpy 5.2 LTS on the Python 3.13 of the Debian trixie root (tools/blender_root.sh), its cp313
# wheels downloaded on the host and installed with pip --target (pip in the root has no index).
PYTHON311 ?= python3.11
WHEELS52  := .cache/wheels-bpy52
SITE52    := .venv-bpy52/site
VERSIONS_TESTS := tests/addon/test_versions.py tests/addon/test_exit_codes.py

.venv-bpy%/.installed: requirements-bpy%.txt
	$(PYTHON311) -m venv .venv-bpy$*
	.venv-bpy$*/bin/python -m pip install --quiet -r requirements-bpy$*.txt
	touch $@

.venv-bpy52/.installed: requirements-bpy52.txt $(VENV2)/.installed
	$(PY2) -m pip download --quiet --only-binary=:all: --python-version 3.13 --implementation cp \
	  --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 \
	  --dest $(WHEELS52) -r requirements-bpy52.txt
	rm -rf $(SITE52)
	$(PY2) -m pip install --quiet --no-index --find-links $(WHEELS52) --only-binary=:all: --python-version 3.13 \
	  --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 \
	  --platform manylinux2014_x86_64 --ignore-requires-python --target $(SITE52) -r requirements-bpy52.txt
	touch $@

# The extension's wheels for every platform, fetched once on the host (the root has no index).
# The NumPy 2 venv (the first one ready) runs pip here and above, so this overlaps the others.
.cache/wheels/.fetched: $(VENV2)/.installed tools/build_extension.py
	$(PY2) tools/build_extension.py --out .cache/dist-versions
	touch $@

# More real architecture for the named-space tests and benchmarks (tools/fetch_scenes.py): four
# OpenArena maps as OBJ in .cache/scenes, from Debian's openarena-088-data (pinned; 72 MB, downloaded
# and unpacked here, not installed). Without apt-get or the package the tests on them skip.
OA_VERSION = 0.8.8-12
OA_PK3     = .cache/debs/usr/share/games/openarena/baseoa/pak6-patch088.pk3
.cache/scenes/.fetched: tools/fetch_scenes.py $(VENV)/.installed
	@mkdir -p .cache/debs
	@if [ ! -f $(OA_PK3) ]; then \
	  if command -v apt-get >/dev/null && command -v dpkg-deb >/dev/null; then \
	    cd .cache/debs && { apt-get -o APT::Sandbox::User=root download openarena-088-data=$(OA_VERSION) || \
	      { [ "$$(id -u)" = 0 ] && apt-get update -qq && \
	        apt-get -o APT::Sandbox::User=root download openarena-088-data=$(OA_VERSION); }; } && \
	    dpkg-deb -x openarena-088-data_$(OA_VERSION)_all.deb . && rm -f openarena-088-data_*.deb; \
	  fi; fi
	@if [ -f $(OA_PK3) ]; then $(PY) tools/fetch_scenes.py --pk3 $(OA_PK3) --out .cache/scenes; \
	else echo "scenes: openarena-088-data $(OA_VERSION) not downloaded: the tests on its maps will skip"; fi
	@touch $@

# The binary tier's Debian trixie root (Blender 4.3, Python 3.13), built once per machine; needs
# root: skipped outside CI when not root or OPENPORTALS_SKIP_BINARY=1, as the tier is.
SKIP_ROOT = [ -z "$$CI" ] && { [ "$$(id -u)" != 0 ] || [ "$$OPENPORTALS_SKIP_BINARY" = 1 ]; }
root:
	@if $(SKIP_ROOT); then echo "root: SKIPPED (needs root; CI builds it)"; else bash tools/blender_root.sh ensure; fi

## setup: every environment of `make test`, built in parallel (a fresh machine's first run):
## the venvs and the Debian root download at the same time
setup:
	$(MAKE) --no-print-directory -j6 --output-sync=target $(VENV)/.installed $(VENV2)/.installed \
	  .venv-bpy42/.installed .venv-bpy45/.installed root .venv-bpy52/.installed .cache/wheels/.fetched \
	  $(VENV)/.render-installed .cache/scenes/.fetched

test-bpy42 test-bpy45: test-bpy%: .venv-bpy%/.installed .cache/wheels/.fetched
	OPENPORTALS_EXPECT_BPY=$(shell echo $* | sed 's/./&./') .venv-bpy$*/bin/python tools/run_versions.py -q \
	  -p no:cacheprovider --basetemp=$(CURDIR)/.cache/pytest-bpy$* $(VERSIONS_TESTS)

# Needs root, like the binary tier: skipped outside CI when not root or OPENPORTALS_SKIP_BINARY=1.
test-bpy52: .venv-bpy52/.installed .cache/wheels/.fetched
	@if $(SKIP_ROOT); then \
	  echo "test-bpy52: SKIPPED (the Debian trixie root needs root; CI runs it)"; else \
	  bash tools/blender_root.sh exec env PYTHONPATH=$(CURDIR)/$(SITE52) OPENPORTALS_EXPECT_BPY=5.2 python3 \
	  tools/run_versions.py -q -p no:cacheprovider --basetemp=$(CURDIR)/.cache/pytest-bpy52 $(VERSIONS_TESTS); fi

## test-versions: the add-on's subset tier on bpy 4.2 LTS, 4.5 LTS and 5.2 LTS, in parallel
## (5.0.1 runs it, with the full add-on tier, in `make test`)
test-versions:
	$(MAKE) --no-print-directory -j3 --output-sync=target test-bpy42 test-bpy45 test-bpy52

## demo: the main job on a bundled sample, results and a picture in out/demo
demo: $(VENV)/.installed
	$(PY) -m tools.demo --out out/demo

## test: lint, every test on NumPy 1.26 (with bpy 5.0.1) beside the core's tests on NumPy 2 (both
## mostly on one core: side by side they take the longer one's time, docs/versions.md), then the
## version matrix (bpy 4.2, 4.5, 5.2; three processes at once)
test: setup
	$(MAKE) --no-print-directory -j2 --output-sync=target test-main test-np2
	$(MAKE) --no-print-directory test-versions

## test-main: ruff, then tests/ (core, add-on on bpy 5.0.1, tools, the Blender 4.3 binary tier)
test-main: $(VENV)/.installed .cache/wheels/.fetched
	$(PY) -m ruff check .
	$(PY) -m pytest -q -p no:cacheprovider tests

## test-np2: the core's tests on NumPy 2
test-np2: $(VENV2)/.installed
	$(PY2) -m pytest -q -p no:cacheprovider tests/core

## bench: the benchmarks at their default sizes (installs their own peers; under 15 minutes):
## core vs C++/scipy/PoreSpy, voxelizer vs trimesh, the paper's claims, the named-space scores,
## the light portals' fit, the polygons stage's share and the memory figure's error, one case of the
## light portals' renders as a smoke run (to out/bench), and Mitsuba's path against portalpath at
## equal time beside Cycles with and without path guiding, short (docs/rendering.md)
bench: $(VENV)/.installed $(VENV)/.render-installed
	$(PY) -m pip install --quiet -r bench/requirements.txt
	$(PY) bench/bench_core.py --porespy-max 256
	$(PY) bench/bench_voxelize.py --trimesh-max 256
	$(PY) bench/claims.py
	$(PY) bench/regions.py --out out/bench
	$(PY) bench/light_portals_fit.py
	$(PY) bench/bench_extract_share.py
	$(PY) bench/light_portals.py --quick --out out/bench
	$(PY) bench/render_portals.py --quick --cycles --out out/bench

## bench-full: the long runs behind the rest of docs/ (an hour or more): the light portals' renders
## (every case; CSV, JSON and charts into docs/), the resolution sweep to 512, the named-space
## scores under shifts and turns (make bench scores them unmoved, to out/bench), scaling to 512^3,
## the whole operator's stages
bench-full: bench
	$(PY) bench/light_portals.py
	$(PY) bench/light_portals_chart.py
	$(PY) bench/sweep.py --merge 0 --out docs
	$(PY) bench/regions.py --full
	$(PY) bench/bench_scaling.py
	$(PY) bench/bench_operator.py
	$(PY) bench/render_portals.py --cycles --out out/bench

## extension: one extension zip per platform (with its wheels) in dist/
extension: $(VENV)/.installed
	$(PY) tools/build_extension.py --out dist

clean:
	rm -rf $(VENV) $(VENV2) .venv-bpy42 .venv-bpy45 .venv-bpy52 out dist .pytest_cache
