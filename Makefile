# skidsteer_sim: `make demo` runs the main job, `make test` the test suite.
# Both create .venv/ on first use (tools/bootstrap_venv.sh).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# DDS traffic stays on this machine, in a domain of this run's own (tests pick their own too).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= $(shell echo $$(( $$$$ % 90 + 10 )))

# The tests in one pytest-xdist worker per core: most of the suite waits on processes and
# DDS, not on the CPU, and `worksteal` hands an idle worker the tests another has not started,
# so the long calibrations do not queue behind each other.  PYTEST_WORKERS=0: in one process.
PYTEST_WORKERS ?= auto
PYTEST_DISTRIBUTE := -n $(PYTEST_WORKERS) --dist worksteal

.PHONY: venv test check lint typecheck pytest soak demo run reproduce bench docs calibration-example lock clean

venv: $(STAMP)

$(STAMP): setup.py setup.cfg package.xml constraints.txt tools/bootstrap_venv.sh tools/lock.py \
		tools/build_interfaces.sh skidsteer_sim/cli/build_interfaces.py
	bash tools/bootstrap_venv.sh $(PYTHON) $(VENV)
	touch $@

test: lint typecheck pytest

# The edit loop's tier: lint, types, and the tests that start no process, no DDS and build
# nothing (pytest.ini's markers); `make test` runs everything, as CI does.
check: lint typecheck $(STAMP)
	$(VPY) -m skidsteer_sim.model.warm_up
	$(VPY) -m pytest $(PYTEST_DISTRIBUTE) -m "not ros and not process and not heavy and not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check skidsteer_sim test bench tools

typecheck: $(STAMP)
	$(VENV)/bin/mypy

# The ten slowest tests are listed at the end: what the suite's time is spent on.
# The compiled physics is warmed first (a second when the cache is warm): the parallel
# workers then load it instead of compiling it side by side.
pytest: $(STAMP)
	$(VPY) -m skidsteer_sim.model.warm_up
	$(VPY) -m pytest $(PYTEST_DISTRIBUTE) --durations=10

soak: $(STAMP)
	$(VPY) -m pytest -m slow -s

demo: $(STAMP)
	$(VPY) -m skidsteer_sim.cli.demo

run: $(STAMP)
	$(VENV)/bin/skidsteer_sim_node --ros-args --params-file config/skidsteer_sim.yaml

reproduce: $(STAMP)
	$(VPY) tools/reproduce_paper.py

bench: $(STAMP)
	$(VPY) bench/run_all.py

calibration-example: $(STAMP)
	VENV_BIN=$(VENV)/bin bash tools/calibration_example.sh

docs: $(STAMP)
	$(VPY) -m skidsteer_sim.cli.parameter_docs yaml > config/skidsteer_sim.yaml
	$(VPY) -m skidsteer_sim.cli.parameter_docs readme README.md

# constraints.txt: what the project's extras and the interface build resolve to today, in a
# fresh venv (PyPI's ROS wheels included).  Run it, then `make test`, to move the lock on.
LOCK_VENV := build/lock-venv
lock:
	rm -rf $(LOCK_VENV)
	SKIDSTEER_SIM_UNLOCKED=1 bash tools/bootstrap_venv.sh $(PYTHON) $(LOCK_VENV)
	$(PYTHON) tools/lock.py write $(LOCK_VENV) > constraints.txt
	rm -rf $(LOCK_VENV)

clean:
	rm -rf $(VENV) build install log .pytest_cache .mypy_cache .ruff_cache
