"""The small 5x5 scenario that tests in several folders share: ``from small_scenario import
small_scenario_dict`` (pytest puts tests/ on ``sys.path`` with the root conftest.py), or the
``small_data`` / ``small_scenario`` fixtures of tests/conftest.py."""

from __future__ import annotations

# A 5x5 scenario small enough to reason about by hand.  Rows north to south (first row is y = 4).
#   T at (0, 0), L at (3, 4): d_re from the start = sqrt(3^2 + 4^2) = 5 cells exactly;
#   fewest moves from (0, 0) to (3, 4) = 3 + 4 = 7 (no obstacle on the way).
SMALL_MAP = [
    "...L.",  # y=4
    ".....",  # y=3
    "..C..",  # y=2  C at (2, 2)
    ".F...",  # y=1  F at (1, 1)
    "T....",  # y=0
]


def small_scenario_dict() -> dict:
    return {
        "name": "small",
        "map": list(SMALL_MAP),
        "iot_nodes": [{"cell": [2, 0], "data_mb": 10}, {"cell": [4, 3], "data_mb": 20}],
        "jammers": [{"cell": [4, 0]}],
    }
