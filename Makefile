# Quick start: `make demo` and `make test`. Both create the virtual environment when needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench lock clean

# constraints.txt pins the versions CI was green with (`make lock` refreshes it); the package
# itself pins nothing.
$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[test]'
	touch $(STAMP)

lock: $(STAMP)
	$(BIN)/python -m pip freeze --exclude-editable > constraints.txt

demo: $(STAMP)
	$(BIN)/loadmaster demo --exit-when-done

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy server protocol warehouse warehousim runrecord

test: $(STAMP) lint
	$(BIN)/python -m pytest -q -p no:cacheprovider

bench: $(STAMP)
	$(BIN)/python -m bench.run_all --all

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
