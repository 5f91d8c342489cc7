# Two commands on a fresh machine: `make demo` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
OUT := out

CHROMIUM := /usr/bin/chromium

.PHONY: demo test bench clean browser

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e '.[console]'
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e '.[test]'
	touch $@

demo: $(VENV)/.installed
	mkdir -p $(OUT)
	$(BIN)/missionctl sim --scenario no_helpers --log $(OUT)/no_helpers.jsonl --plot $(OUT)/no_helpers.png \
		--trajectory $(OUT)/no_helpers_path.png
	@echo "plots: $(OUT)/no_helpers.png $(OUT)/no_helpers_path.png (missionctl plot $(OUT)/no_helpers.jsonl redraws them)"

# The console's tests drive Debian's chromium (Playwright never downloads a browser here). Installed with
# apt when missing and possible; if it cannot be had, those tests skip and say why.
browser:
	@if [ ! -x $(CHROMIUM) ]; then \
	    echo "installing chromium for the console's browser tests"; \
	    APT="$$([ "$$(id -u)" = 0 ] || echo sudo -n) env DEBIAN_FRONTEND=noninteractive apt-get -y -q"; \
	    ( $$APT install chromium >/dev/null 2>&1 || \
	      ( $$APT update >/dev/null 2>&1 && $$APT install chromium >/dev/null 2>&1 ) ) || \
	    echo "chromium could not be installed: the browser tests will be skipped"; \
	fi

# The checks that keep the contracts come first: lint, types (strict for the core), the layers (pyproject.toml).
test: $(VENV)/.installed-test browser
	$(BIN)/ruff check missionctl tests bench
	$(BIN)/python -m mypy
	$(BIN)/lint-imports --no-cache
	PYTHONDONTWRITEBYTECODE= $(BIN)/python -m pytest -p no:cacheprovider -n 2 --dist loadscope

bench: $(VENV)/.installed-test
	$(BIN)/pip install -q -e '.[bench]'
	for b in bench/*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(OUT)
