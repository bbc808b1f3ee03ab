# visual_servoing_tesse: `make demo` runs the lab headless, `make test` runs every test.
# Every target installs what is missing by itself (Debian's ROS 1 via apt, PyPI into .venv).
SHELL := /bin/bash
ROOT  := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV  := $(ROOT)/.venv
WS    := $(ROOT)/.catkin_ws
SETUP := source $(WS)/devel/setup.bash
PY    := $(VENV)/bin/python

.PHONY: all deps build test lint pytest rostest demo evaluate clean help

all: build

help:
	@echo "make build    install ROS 1 + venv if missing, build $(WS)"
	@echo "make test     lint, pytest, rostest (everything, from scratch if needed)"
	@echo "make demo     headless parking + line following demo -> results/demo/"
	@echo "make evaluate 50 random parking starts + line following at 3 speeds -> results/eval/"
	@echo "make clean    remove the workspace build (keeps .venv)"

deps:
	@bash $(ROOT)/scripts/bootstrap.sh $(ROOT)

build: deps
	@bash $(ROOT)/scripts/build_workspace.sh $(ROOT)

lint: build
	@echo "[lint] ruff"
	@$(VENV)/bin/ruff check $(ROOT)
	@echo "[lint] catkin_lint (errors fail)"
	@$(SETUP) && catkin_lint -q --pkg visual_servoing_tesse $(WS)/src

pytest: build
	@echo "[pytest] library and tools (no ROS master needed)"
	@$(SETUP) && cd $(ROOT) && $(PY) -m pytest test

rostest: build
	@$(SETUP) && bash $(ROOT)/scripts/run_rostests.sh $(ROOT)/test

test: lint pytest rostest

demo: build
	@$(SETUP) && cd $(ROOT) && $(PY) scripts/demo.py --out $(ROOT)/results/demo $(DEMO_ARGS)

evaluate: build
	@$(SETUP) && cd $(ROOT) && $(PY) scripts/evaluate.py --out $(ROOT)/results/eval $(EVAL_ARGS)

clean:
	rm -rf $(WS)/build $(WS)/devel
