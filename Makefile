# Two commands on a fresh machine with Python 3.11 and make:
#   make demo   both paper animations as C3D, their figure frames as PNG, the extension zip
#   make test   lint and the whole test suite (core and Blender; the core again on numpy 2);
#               CI adds Blender 4.2 (make test-bpy42) and OpenSim (make test-opensim)
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: demo test test-bpy42 test-opensim js benchmark clean chromium

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test,blender]"
	touch $@

demo: $(VENV)/.installed
	$(PY) -m arms_animation demo --out $(OUT)
	$(PY) scripts/render_frames.py --motion bending --frames 1,67,108 --view side --out $(OUT)/frames
	$(PY) scripts/render_frames.py --motion lifting --frames 1,26,63,108 --view side --out $(OUT)/frames
	$(PY) scripts/build_extension.py --output-dir $(OUT)/extension

test: $(VENV)/.installed $(VENV)-numpy2/.installed chromium js
	$(PY) -m ruff check .
	$(PY) -m pytest --ignore=tests/in_opensim
	$(VENV)-numpy2/bin/python -m pytest -p no:cacheprovider tests --ignore=tests/blender \
		--ignore=tests/in_opensim

# The browser the viewer's tests drive: the system's chromium (Playwright downloads none).
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
chromium:
	@command -v chromium >/dev/null 2>&1 || { $(SUDO) apt-get update -q && \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; }

# The core again under numpy 2 (bpy 5.0 pins numpy 1.26; a pip install of the core alone may not).
$(VENV)-numpy2/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)-numpy2
	$(VENV)-numpy2/bin/python -m pip install --quiet --upgrade pip
	$(VENV)-numpy2/bin/python -m pip install --quiet -e ".[test]" "numpy>=2"
	touch $@

# The same Blender tests against Blender 4.2 LTS (legacy Action.fcurves path).
$(VENV)-bpy42/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)-bpy42
	$(VENV)-bpy42/bin/python -m pip install --quiet --upgrade pip
	$(VENV)-bpy42/bin/python -m pip install --quiet -e ".[test]" "bpy>=4.2,<4.3"
	touch $@

test-bpy42: $(VENV)-bpy42/.installed
	$(VENV)-bpy42/bin/python -m pytest tests/blender

# three.js for the BVH test, exactly as tests/js/package-lock.json pins it.
js:
	cd tests/js && npm ci --no-audit --no-fund

# OpenSim's own adapters, model loader and inverse kinematics on our exports (a large wheel
# with numpy 2, so an environment of its own; tests/in_opensim skips where it is missing).
$(VENV)-opensim/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)-opensim
	$(VENV)-opensim/bin/python -m pip install --quiet --upgrade pip
	$(VENV)-opensim/bin/python -m pip install --quiet -e ".[test]" "opensim==4.6"
	touch $@

test-opensim: $(VENV)-opensim/.installed
	$(VENV)-opensim/bin/python -m pytest -p no:cacheprovider tests/in_opensim

benchmark: $(VENV)/.installed
	$(PY) benchmarks/core_speed.py
	$(PY) benchmarks/joint_centres_speed.py
	$(PY) benchmarks/pig_angles_speed.py
	$(PY) benchmarks/blender_speed.py
	$(PY) benchmarks/retarget_cli_speed.py
	$(PY) benchmarks/fit_memory.py
	$(PY) benchmarks/batch_speed.py
	$(PY) benchmarks/info_speed.py
	$(PY) benchmarks/refine_cost.py
	$(PY) benchmarks/viewer_speed.py
	$(PY) benchmarks/export_speed.py

clean:
	rm -rf $(OUT) build dist wheels
