# The two commands of the README:
#   make demo   set up .venv and render the lesson scenes into out/
#   make test   set up .venv and run the tests (and ruff)
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
EXTRAS := images,gl,study,workbook,mesh,preview,dev
STAMP  := $(VENV)/.installed-$(shell echo $(EXTRAS) | tr , -)
# The exact versions the suite last passed with (pyproject.toml states the compatible ranges);
# a changed pin reinstalls.  tools/check-latest.sh tries the newest releases (LOCK=/dev/null).
LOCK   := constraints/main.txt
# bpy from PyPI pins numpy 1.26 while OpenImageIO wants numpy 2: Blender gets its own environment.
BLENDER_VENV  := .venv-blender
BLENDER_STAMP := $(BLENDER_VENV)/.installed
BLENDER_LOCK  := constraints/blender.txt
# make extension PLATFORMS=linux-x64,windows-x64,macos-arm64,macos-x64: one zip with every wheel
PLATFORMS ?= linux-x64
# The workbook's exercise panel runs the package in Pyodide, whose Python is 3.13: CI also runs
# the main suite under 3.13 (make test-py313), through the same lock.
PYTHON313 ?= $(shell for p in $$(ls $${PYENV_ROOT:-$$HOME/.pyenv}/versions/3.13*/bin/python3.13 2>/dev/null) $$(command -v python3.13); do "$$p" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 13))' 2>/dev/null && echo "$$p" && break; done)
VENV313   := .venv313
STAMP313  := $(VENV313)/.installed-$(shell echo $(EXTRAS) | tr , -)

.PHONY: demo test test-py313 test-wheel lint bench blender-env extension clean

demo: $(STAMP)
	$(BIN)/raymarch

test: $(STAMP) $(BLENDER_STAMP)
	@tools/install-system.sh $(PYTHON)
	$(BIN)/ruff check raymarch_core tests benchmarks tools blender_addon
	$(BIN)/python -m pytest -n 2
	$(BLENDER_VENV)/bin/python -m pytest -n 2 tests/blender

# The course from a wheel with its extras, in a fresh venv outside the checkout (several
# minutes; the suite runs its bare part): a CI step.
test-wheel: $(STAMP)
	RAYMARCH_WHEEL_TESTS=1 $(BIN)/python -m pytest tests/test_wheel.py

# PY313_TESTS: all of the main suite by default (tests/blender is left out there: bpy needs
# 3.11), as CI runs it; name files to run a part.
PY313_TESTS ?= tests
test-py313: $(STAMP313)
	@tools/install-system.sh $(PYTHON)
	$(VENV313)/bin/python -m pytest -n 2 $(PY313_TESTS)

$(STAMP313): pyproject.toml $(LOCK)
	@test -n "$(PYTHON313)" || { echo "error: no Python 3.13 (pyenv install 3.13, or PYTHON313=/path/to/python3.13)" >&2; exit 1; }
	$(PYTHON313) -m venv $(VENV313)
	$(VENV313)/bin/python -m pip install --quiet -c $(LOCK) --upgrade pip
	$(VENV313)/bin/python -m pip install --quiet -c $(LOCK) -e ".[$(EXTRAS)]"
	@touch $@

blender-env: $(BLENDER_STAMP)

# Python 3.11 with venv only: a zip needs no display, no GL, no browser (make test installs those).
$(BLENDER_STAMP): pyproject.toml $(BLENDER_LOCK)
	@tools/install-system.sh $(PYTHON) --base
	$(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install --quiet -c $(BLENDER_LOCK) --upgrade pip
	$(BLENDER_VENV)/bin/python -m pip install --quiet -c $(BLENDER_LOCK) -e ".[blender]" pytest pytest-xdist
	@touch $@

# Only the Blender environment: Blender's own tool ships in its bpy wheel.
extension: $(BLENDER_STAMP)
	$(BLENDER_VENV)/bin/python tools/build_extension.py --platforms $(PLATFORMS)

bench: $(STAMP)
	$(BIN)/python benchmarks/reference_speed.py
	$(BIN)/python benchmarks/gl_speed.py
	$(BIN)/python benchmarks/preview_fps.py

$(STAMP): pyproject.toml $(LOCK)
	@tools/install-system.sh $(PYTHON) --base
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -c $(LOCK) --upgrade pip
	$(BIN)/python -m pip install --quiet -c $(LOCK) -e ".[$(EXTRAS)]"
	@touch $@

clean:
	rm -rf $(VENV) $(VENV313) $(BLENDER_VENV) out dist .pytest_cache .hypothesis
