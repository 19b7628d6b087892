# Two entry points: `make demo` and `make test`. Each creates .venv on first use.
# The newest of python3.13, python3.12, python3.11 that runs here (a pyenv shim of a version
# that is not active does not), else python3; `make PYTHON=/path/to/python test` picks one.
CANDIDATES := python3.13 python3.12 python3.11
ifeq ($(origin PYTHON),undefined)
PYTHON := $(firstword $(foreach py,$(CANDIDATES),$(shell command -v $(py) >/dev/null 2>&1 \
	&& $(py) -c 'import sys' >/dev/null 2>&1 && echo $(py))) python3)
endif
VERSION_OF = $(shell $(1) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)
PYVER := $(call VERSION_OF,$(PYTHON))
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(PYVER)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
DEMO_OUT ?= demo_out

.PHONY: demo test lint fuzz bench clean

$(STAMP): pyproject.toml
	@if [ -x $(BIN)/python ] && [ "$(call VERSION_OF,$(BIN)/python)" != "$(PYVER)" ]; then \
		echo "$(VENV) has Python $(call VERSION_OF,$(BIN)/python), not $(PYVER): making it again"; \
		rm -rf $(VENV); fi
	@$(PYTHON) -c "import ctypes.util, sys; sys.exit(0 if ctypes.util.find_library('usb-1.0') else 1)" \
		|| ($(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq libusb-1.0-0)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev,ray]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/peoplepose demo --out $(DEMO_OUT)

test: $(STAMP)
	$(BIN)/python -m pytest
	$(MAKE) lint

lint: $(STAMP)
	$(BIN)/ruff check peoplepose tests benchmarks
	$(BIN)/ruff format --check peoplepose tests benchmarks
	$(BIN)/mypy

fuzz: $(STAMP)
	PEOPLEPOSE_FUZZ_EXAMPLES=20000 $(BIN)/python -m pytest tests/fuzz -q

bench: $(STAMP)
	$(BIN)/python benchmarks/detectors.py

clean:
	rm -rf $(VENV) $(DEMO_OUT) .pytest_cache .mypy_cache .ruff_cache
