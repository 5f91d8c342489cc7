# Two commands on a fresh machine: `make demo` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
OUT := out

.PHONY: demo test bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e '.[test]'
	touch $@

demo: $(VENV)/.installed
	mkdir -p $(OUT)
	$(BIN)/missionctl sim --scenario no_helpers --plot $(OUT)/no_helpers.png --trajectory $(OUT)/no_helpers_path.png
	@echo "plots: $(OUT)/no_helpers.png $(OUT)/no_helpers_path.png"

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -p no:cacheprovider

bench: $(VENV)/.installed-test
	$(BIN)/pip install -q -e '.[bench]'
	for b in bench/*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(OUT)
