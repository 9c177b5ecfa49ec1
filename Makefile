# The two commands of the README:
#   make demo   set up .venv and render the lesson scenes into out/
#   make test   set up .venv and run the tests (and ruff)
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
EXTRAS := images,gl,study,dev
STAMP  := $(VENV)/.installed-$(shell echo $(EXTRAS) | tr , -)

.PHONY: demo test lint bench clean

demo: $(STAMP)
	$(BIN)/raymarch

test: $(STAMP)
	@tools/check-system.sh $(PYTHON) --gl
	$(BIN)/ruff check raymarch_core tests benchmarks tools
	$(BIN)/python -m pytest -n 2

bench: $(STAMP)
	$(BIN)/python benchmarks/reference_speed.py
	$(BIN)/python benchmarks/gl_speed.py

$(STAMP): pyproject.toml
	@tools/check-system.sh $(PYTHON)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[$(EXTRAS)]"
	@touch $@

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
