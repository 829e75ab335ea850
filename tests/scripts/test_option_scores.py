"""scripts/option_scores.py on the shipped default planner: the landing period, and scores that stay small."""

import importlib.util
from pathlib import Path

import numpy as np

ROOT = Path(__file__).parents[2]
spec = importlib.util.spec_from_file_location("option_scores", ROOT / "scripts" / "option_scores.py")
option_scores = importlib.util.module_from_spec(spec)
spec.loader.exec_module(option_scores)
MODEL = ROOT / "src" / "hdrl_planner" / "hdrl_planner" / "models" / "tbh_ddpg_default.pt"


def test_the_shipped_planner_lands_with_the_land_score_on_top_and_bounded_scores():
    # scenario 1, hdrl eval's first seed: the shipped planner lands (1082.1, docs/LEARNER.md).  Below
    # E = 2 the periods are the last hovers on L and the landing: the land-now flag is 1 only in the
    # last one, where the option is LAND (5), the argmax of the six scores.  Trained with the softmax
    # critic, no score is anywhere near the ~3e5 of the raw-score models.
    rows, summary = option_scores.option_scores(MODEL, "1", 424242, energy_below=2.0)
    assert summary["landed"] and not summary["crashed"]
    assert rows and [r[3] for r in rows] == [False] * (len(rows) - 1) + [True]
    period, cell, energy, flag, option, scores = rows[-1]
    assert energy <= 1.0 and option == 5 == int(np.argmax(scores))
    assert max(np.abs(r[5]).max() for r in rows) < 1e4
