# retailmap: `make demo` runs the main job, `make test` the test suite. Both create .venv first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DEMO_OUT ?= demo_out

.PHONY: demo test test-all lint bench clean browser

# The browser tests drive Debian's chromium (Playwright with the system executable; no browser download).
CHROMIUM ?= /usr/bin/chromium

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/retailmap demo --out $(DEMO_OUT)

browser:
	@test -x $(CHROMIUM) || { \
	  echo "installing Debian's chromium for the browser tests"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq chromium >/dev/null; }

test: $(STAMP) browser
	$(BIN)/pytest -q

test-all: $(STAMP) browser
	$(BIN)/pytest -q -m ""

lint: $(STAMP)
	$(BIN)/ruff check retailmap tests benchmarks
	$(BIN)/ruff format --check retailmap tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)
	cd benchmarks && ../$(BIN)/python run_all.py

clean:
	rm -rf $(VENV) $(DEMO_OUT) .pytest_cache .mypy_cache .ruff_cache
