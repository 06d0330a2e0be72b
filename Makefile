# Entry points; `make setup` is idempotent and fast once everything is installed.
PY_DEBIAN ?= /usr/bin/python3
VENV ?= .venv-pypi
export OMP_NUM_THREADS := 1

.PHONY: setup setup-venv fracture demo test bench

# Debian packages (YADE, numpy, ...) + editable install into Debian's python
setup:
	bash docker/install.sh

# same, plus the venv with current PyPI releases
setup-venv:
	bash docker/install.sh --pypi-venv $(VENV)

# the headline case: gas invasion of a compacted sediment, fixed against movable grains.
# -L yade_bridge.noremote: yade opens neither its TCP prompt nor its XML-RPC server
fracture: setup
	yade -L yade_bridge.noremote -x cases/fracture.py

# standalone fixed-grain drainage demo (no YADE needed)
demo: setup
	$(PY_DEBIAN) cases/demo_drainage.py --out runs/demo

# the suite under Debian's python (YADE tests in subprocesses), then the solver tests under
# the PyPI releases (own numba cache; the kinematic case findings, pure lsmpqs physics already
# run under Debian's python, are left out there to keep CI short); both always run, fails if
# either fails.
test: setup-venv
	rc=0; \
	$(PY_DEBIAN) -m pytest || rc=$$?; \
	NUMBA_CACHE_DIR=$(CURDIR)/.numba-cache-pypi $(VENV)/bin/python -m pytest -m "not yade" \
		--ignore tests/test_kinematic_findings.py || rc=$$?; \
	exit $$rc

# speed benchmark under Debian's python
bench: setup
	$(PY_DEBIAN) benchmarks/speed.py
