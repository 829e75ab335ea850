# Two commands: `make demo` and `make test`.  Both create .venv if missing and install into it.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export MPLBACKEND := Agg

.PHONY: install demo test bench results reproduce clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python requirements.txt pyproject.toml
	$(BIN)/pip install --quiet -r requirements.txt
	$(BIN)/pip install --quiet --no-deps -e .
	touch $(STAMP)

install: $(STAMP)

# The main job: the shipped TBH-DDPG planner flies scenario 1 through the ROS 2 graph (uav_sim,
# iot_field, planner and the bag recorder, each its own process), then the bag is read back.
DEMO_RUN ?= runs/demo
demo: install
	rm -rf $(DEMO_RUN)
	$(BIN)/hdrl bringup --scenario 1 --policy learned --seed 0 --real-time-factor 20 --run-dir $(DEMO_RUN) --quiet
	$(BIN)/hdrl bag info $(DEMO_RUN)
	$(BIN)/hdrl bag replay $(DEMO_RUN) --plot $(DEMO_RUN)/mission.png

test: install
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/python benchmarks/sim_throughput.py

clean:
	rm -rf build install log ros2_ws/build ros2_ws/install ros2_ws/log out .pytest_cache

results: install  # regenerate docs/RESULTS.md (evaluates), LEARNER.md and PLANNERS.md (from their JSON)
	$(BIN)/python scripts/make_results.py
	$(BIN)/python scripts/make_learner_report.py --from-json
	$(BIN)/python scripts/compare_planners.py --from-json

reproduce: install  # regenerate docs/REPRODUCTION.md and its figures from docs/results/reproduce/ (no training)
	$(BIN)/hdrl reproduce
