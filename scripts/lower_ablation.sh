#!/usr/bin/env bash
# Why the paper-faithful lower DDPG splits worse than an equal split: the lower level learns alone
# (the climb expert flies every episode, agent.expert_flies_upper) on scenario 1 for 150 episodes,
# paper preset plus one change at a time.  Then, per run:
#   python scripts/gap_decomposition.py runs/ablation/<run>/actors.pt --episodes 3
# ("greedy flight + learned split" and its per-slot efficiency against the equal split).
# Two runs at a time (2 cores), about 5 minutes in all.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-.venv/bin}
BASE=(--preset paper --scenario 1 --episodes 150 --seed 0 --backend direct --no-tensorboard
      --set agent.expert_flies_upper=true --set agent.upper_expert=climb --set agent.lower.learning_starts=1000)
run() { local name=$1; shift; "$BIN/hdrl" train "${BASE[@]}" --out "runs/ablation/$name" "$@" > "runs/ablation/$name.log" 2>&1; }
mkdir -p runs/ablation
(run a-paper; run c-nodes-tau --set agent.lower_inputs=nodes --set agent.lower.tau=0.005) &
(run b-nodes --set agent.lower_inputs=nodes
 run d-nodes-tau-expert --set agent.lower_inputs=nodes --set agent.lower.tau=0.005 --set agent.lower.expert_weight=50
 run e-maps-tau-expert --set agent.lower.tau=0.005 --set agent.lower.expert_weight=50) &
wait
for r in runs/ablation/*/; do echo "== $r"; "$BIN/python" scripts/gap_decomposition.py "$r/actors.pt" --episodes 3; done
