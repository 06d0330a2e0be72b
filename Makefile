# Entry points; `make setup` is idempotent and fast once everything is installed.
PY_DEBIAN ?= /usr/bin/python3
VENV ?= .venv-pypi
export OMP_NUM_THREADS := 1

.PHONY: setup setup-venv fracture fracture3d readme-figures readme-figures-3d crossover opening-shape demo test bench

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

# the README's two fracture figures: the headline case, then its figures copied into docs/figures
readme-figures: fracture
	cp runs/fracture/gas_configurations.png docs/figures/fracture_gas.png
	cp runs/fracture/capillary_curves.png docs/figures/fracture_curves.png

# the same question in a 3D sample of 500 spheres
fracture3d: setup
	yade -L yade_bridge.noremote -x cases/fracture3d.py

# the README's 3D figure: the 3D case, then its sections copied into docs/figures
readme-figures-3d: fracture3d
	cp runs/fracture3d/gas_configurations.png docs/figures/fracture3d_gas.png

# the crossover map: fracture.py over r_min and sigma'_v, two runs at once (about 13 min on 2 cores); run
# again, it finishes what a stop left and skips finished runs. CROSSOVER_SETTING=full: 300 grains, 3 seeds
CROSSOVER_DIR ?= runs/crossover
CROSSOVER_SETTING ?= quick
crossover: setup
	$(PY_DEBIAN) cases/crossover.py table $(CROSSOVER_DIR) --setting $(CROSSOVER_SETTING)
	$(PY_DEBIAN) cases/crossover.py run $(CROSSOVER_DIR)
	$(PY_DEBIAN) cases/crossover.py gather $(CROSSOVER_DIR) --results docs/results

# the report's case at three curvature increments: does a finer one open a thin fracture?
opening-shape: setup
	$(PY_DEBIAN) cases/opening_shape.py --results docs/results

# standalone fixed-grain drainage demo (no YADE needed)
demo: setup
	$(PY_DEBIAN) cases/demo_drainage.py --out runs/demo

# the suite under Debian's python (YADE tests in subprocesses), then the solver tests under
# the PyPI releases (own numba cache). Of the kinematic case findings, pure lsmpqs physics already
# run under Debian's python and tens of minutes under the venv, the venv runs only the tests of
# the cases' crack planes and ensembles (cases/_cracks, cases/_ensemble: under a second), which
# call the library APIs the cases use. Both always run; fails if either fails.
FINDINGS_IN_VENV := crack_plane or ensemble
test: setup-venv
	rc=0; \
	$(PY_DEBIAN) -m pytest || rc=$$?; \
	NUMBA_CACHE_DIR=$(CURDIR)/.numba-cache-pypi $(VENV)/bin/python -m pytest -m "not yade" \
		-k "not test_kinematic_findings or $(FINDINGS_IN_VENV)" || rc=$$?; \
	exit $$rc

# speed benchmark under Debian's python
bench: setup
	$(PY_DEBIAN) benchmarks/speed.py
