"""How close the ETA of a running trial (``hdrl reproduce --status`` and the sweep's progress lines)
comes to the time its training really took, on the committed full-preset training curves.

Leave one out: for each done training of a class (training preset, algorithm, hidden size, length)
with 3 or more done, its curve cut at 5-75% of its episodes is timed forward by
``plan.eta_min`` from its pace alone and with the profile of the others (at most 10, per-episode
median, as ``plan.PaceProfiles`` builds it), against the seconds its remaining episodes took.
Prints the median relative error per class and cut.

    .venv/bin/python benchmarks/eta_backtest.py
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "hdrl_planner"))

from hdrl_planner.reproduce.plan import (  # noqa: E402
    RESULTS_SUBDIR, episode_walls_s, eta_min, make_plan, plan_done, rate_key,
)
from hdrl_planner.reproduce.spec import load_experiments  # noqa: E402

CUTS = (0.05, 0.1, 0.25, 0.5, 0.75)


def done_curves() -> dict[tuple, list[list[float]]]:
    plan = make_plan(load_experiments(), "full")
    out: dict[tuple, list[list[float]]] = {}
    for tid, t in sorted(plan.trials.items()):
        if not any(plan_done(plan, ROOT, u.experiment, tid) for u in t.uses):
            continue
        curve = next((w for d in sorted((ROOT / RESULTS_SUBDIR).glob(f"*/{tid}"))
                      if len(w := episode_walls_s(d)) >= t.spec.episodes), None)
        if curve is not None:
            out.setdefault((rate_key(t.spec), t.spec.episodes), []).append(curve[:t.spec.episodes])
    return out


def main() -> None:
    print("| class | trainings | " + " | ".join(f"{c:.0%} done: pace / profile" for c in CUTS) + " |")
    print("|---|---|" + "---|" * len(CUTS))
    for (key, episodes), curves in done_curves().items():
        if len(curves) < 3:
            continue
        errors = {c: ([], []) for c in CUTS}
        for i, curve in enumerate(curves):
            others = [c for j, c in enumerate(curves) if j != i][:10]
            profile = [statistics.median(col) for col in zip(*others)]
            for cut in CUTS:
                done = int(cut * episodes)
                truth = sum(curve[done:]) / 60
                errors[cut][0].append(abs(eta_min(curve[:done], episodes) - truth) / truth)
                errors[cut][1].append(abs(eta_min(curve[:done], episodes, profile) - truth) / truth)
        cells = [f"{statistics.median(a):.0%} / {statistics.median(b):.0%}" for a, b in errors.values()]
        print(f"| {key[0]} {key[1]} h{key[2]}, {episodes} episodes | {len(curves)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
