"""The convergence rule and moving average of scripts/make_results.py, on hand-made curves."""

import importlib.util
from pathlib import Path

import numpy as np

spec = importlib.util.spec_from_file_location("make_results", Path(__file__).parents[1] / "scripts" / "make_results.py")
make_results = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_results)


def test_moving_average_is_trailing_and_shorter_at_the_start():
    # window 2 over [1, 3, 5, 7]: [1/1, (1+3)/2, (3+5)/2, (5+7)/2]
    np.testing.assert_allclose(make_results.moving_average(np.array([1.0, 3, 5, 7]), 2), [1, 2, 4, 6])


def test_convergence_episode_is_the_first_after_which_the_average_stays_close():
    # window 1 (the average is the curve itself): final 100; within 5 % means 95..105.
    # Episode values: 0, 50, 96, 80, 99, 101, 100 -> the last excursion outside is episode 4 (80),
    # so convergence is at episode 5.
    r = np.array([0.0, 50, 96, 80, 99, 101, 100])
    assert make_results.convergence_episode(r, window=1, tol=0.05) == 5


def test_a_curve_inside_the_band_from_the_start_converges_at_episode_1():
    assert make_results.convergence_episode(np.full(10, -3.0), window=3) == 1
