# Gabor Designer. Fresh machine: `make run` (main job) and `make test` (all checks).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: run test lint typecheck pytest bench schema docs docs-images clean system-deps venv goldens node-deps bpy-env
NODE_DIR := tests/node
NODE_STAMP := $(NODE_DIR)/node_modules/.package-lock.json

system-deps:
	@bash .ci/system-deps.sh

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[gui,dev,docs,cluster]'
	@touch $(STAMP)

venv: $(STAMP)

# The Khronos glTF validator (npm package gltf-validator) for the bake tests.
$(NODE_STAMP): $(NODE_DIR)/package.json $(NODE_DIR)/package-lock.json
	cd $(NODE_DIR) && npm ci --no-audit --no-fund --loglevel=error

node-deps: $(NODE_STAMP)

# Blender as a Python module (bpy, 519 MB wheel; Python 3.11 exactly) in an environment of its
# own, so the project's pins stay as they are: the osl export's tests render with its Cycles
# (tests/blender_osl.py). Made once, reused (ignored by git).
BPY_PYTHON ?= python3.11
BPY_VENV := .venv-bpy
BPY_STAMP := $(BPY_VENV)/.installed-stamp
$(BPY_STAMP):
	$(BPY_PYTHON) -m venv $(BPY_VENV)
	$(BPY_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(BPY_VENV)/bin/python -m pip install --quiet bpy==4.2.0
	@touch $(BPY_STAMP)

bpy-env: $(BPY_STAMP)

# MathJax for the documentation site (npm package mathjax, copied into site/_static).
DOCS_NODE_DIR := docs/node
DOCS_NODE_STAMP := $(DOCS_NODE_DIR)/node_modules/.package-lock.json
$(DOCS_NODE_STAMP): $(DOCS_NODE_DIR)/package.json $(DOCS_NODE_DIR)/package-lock.json
	cd $(DOCS_NODE_DIR) && npm ci --no-audit --no-fund --loglevel=error

# The GUI on the default preset; without a display, one line says so and the default preset is
# rendered headlessly instead (out/default.png and out/default.exr).
run: system-deps $(STAMP)
	@$(BIN)/gabor-designer gui presets/default.json || { \
		status=$$?; [ $$status -eq 2 ] || exit $$status; \
		$(BIN)/gabor-designer render presets/default.json -o out/default.png -o out/default.exr; }

lint: $(STAMP)
	$(BIN)/ruff check .

typecheck: $(STAMP)
	$(BIN)/mypy

# Under xvfb-run for the GUI tests. Without it the GUI tests skip, unless CI is set (to
# anything but "", 0, false, no, off): CI promises Xvfb, so its absence fails the run, and
# pytest itself then fails every skip (tests/ci_guard.py).
pytest: system-deps $(STAMP) $(NODE_STAMP) $(DOCS_NODE_STAMP) $(BPY_STAMP)
	@if command -v xvfb-run >/dev/null 2>&1; then \
		xvfb-run -a -s '-screen 0 1600x1000x24' $(BIN)/python -m pytest --durations=25; \
	else \
		case "$$(printf '%s' "$${CI:-}" | tr '[:upper:]' '[:lower:]')" in \
		""|0|false|no|off) echo "note: no xvfb-run; the GUI tests will be skipped" >&2; \
			$(BIN)/python -m pytest --durations=25;; \
		*) echo "error: CI=$$CI but xvfb-run is missing (Debian package xvfb, installed by" \
			".ci/system-deps.sh): the GUI tests cannot run" >&2; exit 1;; \
		esac; \
	fi

test: system-deps $(STAMP) lint typecheck pytest

# Regenerate tests/data/goldens/ (not part of `make test`: an accidental change of output must
# fail the tests). Refuses to change an existing golden value unless RENDERER_VERSION in
# designer/version.py was bumped; ACCEPT="stem ..." names presets edited on purpose.
goldens: $(STAMP)
	$(BIN)/python tests/goldens.py $(if $(ACCEPT),--accept $(ACCEPT))

bench: system-deps $(STAMP)
	$(BIN)/python bench/bench_reference.py
	$(BIN)/python bench/bench_render.py
	$(BIN)/python bench/bench_phasor.py
	$(BIN)/python bench/bench_export.py
	$(BIN)/python bench/bench_gallery.py
	$(BIN)/python bench/bench_gui.py
	$(BIN)/python bench/bench_bake.py
	$(BIN)/python bench/bench_fit.py
	$(BIN)/python bench/bench_cluster.py

# The documentation site, into site/ (open site/index.html; offline, no server). Warnings are
# errors. The executed notebooks and the gallery renders are cached in build/docs/, so a
# rebuild with nothing changed takes seconds. The GL renders need EGL (system-deps).
docs: system-deps $(STAMP) $(DOCS_NODE_STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html -d build/docs/doctrees docs site

# The README's and the docs' figures, regenerated from the code (contact sheet of every preset, GUI
# screenshot, material mappings).
docs-images: system-deps $(STAMP)
	$(BIN)/python docs/make_images.py

schema: $(STAMP)
	$(BIN)/python -c "import designer.spec as s; s.write_schema()"

clean:
	rm -rf $(VENV) $(BPY_VENV) out build site *.egg-info .pytest_cache .mypy_cache .ruff_cache $(NODE_DIR)/node_modules \
		$(DOCS_NODE_DIR)/node_modules
