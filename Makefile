# Two front doors: `make explore` (set up, then one 1000-step episode) and `make test` (set up, then the tests).
VENV ?= .venv
PY := $(VENV)/bin/python
# The CPU build of torch; on a machine with a CUDA GPU, `make TORCH=torch setup` takes the default build.
TORCH ?= torch==2.13.0
SCENE ?= procedural:small:0
# empty: `symnav explore`'s default policy (symnav.policy.DEFAULT_POLICY); `make explore POLICY=s-ans-fc` picks one
POLICY ?=

.PHONY: setup explore test lint docs

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q "$(TORCH)"
	$(PY) -m pip install -q -e ".[dev]"
	touch $@

explore: setup
	$(VENV)/bin/symnav explore --scene $(SCENE) $(if $(POLICY),--policy $(POLICY)) --steps 1000 --seed 0

# The report's browser test needs Debian's headless chromium (installed here if missing, as root); with
# SYMNAV_REQUIRE_BROWSER=1 it fails rather than skips when there is none.
test: setup
	[ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ] || { apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium chromium-driver; }
	$(VENV)/bin/symnav data fetch
	$(VENV)/bin/ruff check symnav tests scripts examples
	$(MAKE) docs
	SYMNAV_REQUIRE_BROWSER=1 $(VENV)/bin/pytest -q -n 2

lint: setup
	$(VENV)/bin/ruff check symnav tests scripts examples

# The reference (docs/ and the API reference from the docstrings) into site/; any warning fails it.
docs: setup
	$(VENV)/bin/mkdocs build --strict --quiet
