# visual_servoing_tesse: `make demo` runs the lab headless, `make test` runs every test.
# Every target installs what is missing by itself (Debian's ROS 1 via apt, PyPI into .venv).
SHELL := /bin/bash
ROOT  := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV  := $(ROOT)/.venv
WS    := $(ROOT)/catkin_ws
SETUP := source $(WS)/devel/setup.bash
PY    := $(VENV)/bin/python

.PHONY: all deps build test test-quick lint compat pytest rostest test-oldest test-debian11 demo evaluate clean help

all: build

help:
	@echo "make build    install ROS 1 + venv if missing, build $(WS)"
	@echo "make test     lint, compat, pytest, rostest (everything, from scratch if needed)"
	@echo "make test-quick  ruff + the library's unit tests (< 2 min), for the edit-test loop"
	@echo "make compat   Python 3.8: vermin finds no newer syntax or API, pip resolves its pins"
	@echo "make test-oldest  pytest in .venv-oldest: the oldest supported numpy/OpenCV/... pins"
	@echo "make test-debian11  pytest + rostests on Debian 11 (Python 3.9) in a cached chroot (root)"
	@echo "make demo     headless parking + line following demo -> results/demo/"
	@echo "make evaluate 50 random parking starts + line following at 3 speeds -> results/eval/"
	@echo "make briefing docs/briefing.md's figures -> docs/briefing/ (CHECK=1: fail if they changed)"
	@echo "make tune     search the controller's gains (Optuna) -> results/tune/ (TUNE_ARGS=\"--trials 6 --jobs 2\")"
	@echo "make clean    remove the workspace build (keeps .venv)"

deps:
	@bash $(ROOT)/scripts/bootstrap.sh $(ROOT)

# the course's own files (git-ignored): COURSE_DIR=DIR, or ../shared when it has reference/
COURSE_DIR ?= $(if $(wildcard $(ROOT)/../shared/reference/),$(ROOT)/../shared,)

build: deps
	@bash $(ROOT)/scripts/build_workspace.sh $(ROOT)
	@$(if $(COURSE_DIR),$(PY) $(ROOT)/scripts/course_files.py --from $(COURSE_DIR),true)

lint: build
	@echo "[lint] ruff"
	@$(VENV)/bin/ruff check $(ROOT)
	@echo "[lint] catkin_lint (errors fail)"
	@$(SETUP) && catkin_lint -q --pkg visual_servoing_tesse $(WS)/src

# Python 3.8 (ROS Noetic) and newer: no syntax or library API of a newer Python (vermin,
# annotations included), and requirements.txt's pins for 3.8 resolve (pip, no install).
compat: build
	@echo "[compat] vermin: Python 3.8 or newer, annotations evaluated"
	@cd $(ROOT) && $(VENV)/bin/vermin -q -t=3.8- --eval-annotations --feature union-types \
		--violations --no-tips src scripts computer_vision test \
		|| { echo "[compat] the code needs a Python newer than 3.8 (above)"; exit 1; }
	@bash $(ROOT)/scripts/check_requirements.sh 3.8 $(PY)

pytest: build
	@echo "[pytest] library and tools (no ROS master needed)"
	@$(SETUP) && cd $(ROOT) && $(PY) -m pytest test

rostest: build
	@$(SETUP) && bash $(ROOT)/scripts/run_rostests.sh $(ROOT)/test

test: lint compat pytest rostest

# pytest on the oldest supported libraries (requirements.txt's Python 3.8-3.10 pins: numpy
# 1.24, OpenCV 4.8, ...) installed for this machine's ROS Python, in .venv-oldest.
# (Node scripts started by tests run through the workspace's relays, i.e. .venv.)
test-oldest: build
	@$(PY) $(ROOT)/scripts/requirements_for.py 3.10 $(ROOT)/requirements.txt > $(WS)/oldest-requirements.txt
	@VENV=.venv-oldest REQUIREMENTS=catkin_ws/oldest-requirements.txt bash $(ROOT)/scripts/bootstrap.sh $(ROOT)
	@echo "[test-oldest] pytest with $$($(ROOT)/.venv-oldest/bin/python -c 'import numpy, cv2; print("numpy", numpy.__version__, "OpenCV", cv2.__version__)')"
	@$(SETUP) && cd $(ROOT) && $(ROOT)/.venv-oldest/bin/python -m pytest test

# pytest and every rostest on Debian 11 (bullseye: Python 3.9, rospy 1.15.9) in a debootstrap
# chroot cached in /var/cache/visual_servoing_tesse/debian11 (DEBIAN11_ROOT); needs root.
# DEBIAN11_TARGETS="rostest" ROSTESTS="x.test": other make targets, some rostests only.
test-debian11:
	@bash $(ROOT)/scripts/test_debian11.sh $(ROOT) $(DEBIAN11_TARGETS)

demo: build
	@$(SETUP) && cd $(ROOT) && $(PY) scripts/demo.py --out $(ROOT)/results/demo $(DEMO_ARGS)

evaluate: build
	@$(SETUP) && cd $(ROOT) && $(PY) scripts/evaluate.py --out $(ROOT)/results/eval $(EVAL_ARGS)

# docs/briefing.md's figures into docs/briefing/ (PNGs + figures.json); CHECK=1 recomputes
# them and fails, naming the figure, where they differ from the committed figures.json
.PHONY: briefing
briefing: build
	@$(SETUP) && cd $(ROOT) && $(PY) scripts/briefing.py $(if $(CHECK),--check) $(BRIEFING_ARGS)

# gain tuning (docs/tuning.md): an Optuna study in results/tune/study.db (resumed by the next
# call), the front's plot, the importances and the chosen gains' overlay best_parking.yaml
.PHONY: tune
tune: build
	@$(SETUP) && cd $(ROOT) && $(PY) scripts/tune.py --out $(ROOT)/results/tune $(TUNE_ARGS)

clean:
	rm -rf $(WS)/build $(WS)/devel

# The edit-test loop (< 2 min on a quiet 2-core machine): ruff and the ROS-free library's unit
# tests (no workspace, no ROS master, no whole simulated runs; those are in `make test`).
QUICK_TESTS := test_config test_control_drive_gate test_control_line_errors test_control_parking \
	test_control_pure_pursuit test_control_tracker test_geometry_camera test_geometry_camera_info \
	test_geometry_cone_range test_geometry_homography test_labels test_lookahead_law \
	test_readiness test_requirements_for test_ros_image test_sim_schedule test_sim_tracks \
	test_sim_vehicle test_throttle test_vision_channel_order test_vision_cone test_vision_cone_rgb \
	test_vision_lane test_evaluation_metrics test_clock_skew test_course_contract
test-quick: deps
	@echo "[test-quick] ruff"
	@$(VENV)/bin/ruff check $(ROOT)
	@echo "[test-quick] pytest: the library's unit tests ($(words $(QUICK_TESTS)) files; make test runs all)"
	@cd $(ROOT) && $(PY) -m pytest -q -p no:cacheprovider $(addprefix test/,$(addsuffix .py,$(QUICK_TESTS)))
