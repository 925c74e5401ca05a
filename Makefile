# Two commands do all the set-up on a fresh machine with Python 3.11:
#   make demo   installs into .venv (if missing) and runs the main job on its embedded default
#   make test   installs into .venv (if missing) and runs the test suite
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.sila-installed
DEMO_SPEC ?= sweeps/pd-quick.yaml

.PHONY: install demo test lint bench clean

install: $(STAMP)

# constraints.txt pins the tested set; torch==2.13.0 is the local CPU wheel, so no CUDA build is
# pulled. mediapipe 0.10.14 goes in with --no-deps: its protobuf<5 pin stops Ray's node from
# starting, and its opencv-contrib-python clashes with the headless OpenCV (see README).
$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --no-cache-dir -c constraints.txt torch==2.13.0
	$(BIN)/pip install -q --no-cache-dir -c constraints.txt -e ".[dev]"
	$(BIN)/pip install -q --no-cache-dir --no-deps mediapipe==0.10.14
	touch $(STAMP)

# The main job: a quick PD-tuning sweep on embedded Ray (about a minute on 2 cores), then its report.
# Run it again and it resumes: finished trials are kept, not run again.
demo: $(STAMP)
	$(BIN)/sila-orchestrate sweep $(DEMO_SPEC)
	$(BIN)/sila-orchestrate report artifacts/$(basename $(notdir $(DEMO_SPEC)))

# Two pytest-xdist workers: much of the suite waits on Ray starts and subprocesses, so two
# overlap well on 2 cores. Tests on the session's local Ray share one worker (tests/conftest.py).
# A single file runs serially as before: python -m pytest tests/test_x.py
test: $(STAMP)
	$(BIN)/ruff check sila_core orchestrator tests benchmarks
	$(BIN)/python -m pytest -q -rs -n 2 --dist loadgroup

lint: $(STAMP)
	$(BIN)/ruff check sila_core orchestrator tests benchmarks

bench: $(STAMP)
	$(BIN)/python benchmarks/env_throughput.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
