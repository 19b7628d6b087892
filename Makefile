# Two entry points: `make demo` and `make test`. Each creates .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
DEMO_OUT ?= demo_out

.PHONY: demo test lint fuzz bench clean

$(STAMP): pyproject.toml
	@$(PYTHON) -c "import ctypes.util, sys; sys.exit(0 if ctypes.util.find_library('usb-1.0') else 1)" \
		|| ($(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq libusb-1.0-0)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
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
