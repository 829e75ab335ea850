"""docs/REPRODUCTION.md and its figures, from the committed results only (no training, no evaluation).

For each experiment the report reads ``docs/results/reproduce/<experiment>/<trial_id>/``
(``eval.json``, ``metrics.csv``) of the trials its plan names, for the reproduction preset shown
(``auto``: ``full`` once one of its trials is done, else ``quick``), and writes one section: what
was run, the status (``D of P trials``; ``not run yet (0 of P trials)`` when nothing is there), the
figure (PNG, matplotlib Agg, ``docs/results/reproduce/<experiment>/<experiment>*.png``), the table
of our numbers beside the paper's (from the experiment YAML), the paper's claims checked against
ours, and the notes of the YAML.  Every number is computed here from the results, the YAML or
``hdrl_planner.bounds`` / ``hdrl_planner.learning.cost`` (the reward ceiling, Table 5's cost
columns); none is typed.

References: wherever a reward is shown, the greedy and oracle planners (evaluated by every trial
on its own settings and seeds) and the reward ceiling (``hdrl_planner.bounds.reward_ceiling``).
"""

from __future__ import annotations

import csv
import functools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .plan import (Plan, RESULTS_SUBDIR, TrainSpec, done_counts, is_done, is_stale, make_plan, preset_config,
                   read_eval_json, results_dir, scenario_name, trial_layouts)
from .convergence import TOLERANCE, WINDOW, convergence_episode, moving_average
from .fmt import fmt as _fmt
from .fmt import pct as _pct
from .spec import COST_PAPER_COLUMN, COST_RATIO_TOLERANCE, Claim, Experiment
from .summary import Findings, paper_idle_episodes, summary_lines

NOISE_Z = 2.0  # a claim's comparison counts when its difference exceeds this many standard errors (~95 %)
MEDIAN_SE = math.sqrt(math.pi / 2)  # standard error of a median over that of a mean (normal samples)
ALGO_NAMES = {"tbh-ddpg": "TBH-DDPG", "tbjn-ddpg": "TBJN-DDPG", "tbh-sac": "TBH-SAC", "tdma-ddpg": "TDMA-DDPG"}
COLOURS = {"tbh-ddpg": "tab:red", "tbjn-ddpg": "tab:blue", "tbh-sac": "tab:green", "tdma-ddpg": "tab:orange",
           "greedy": "0.35", "oracle": "k"}
PRESET_NAMES = {"paper": "paper preset (Table 4, Algorithm 1)", "default": "default preset (ours)"}


# ---- loading -------------------------------------------------------------------------------------------
@dataclass
class TrialResult:
    trial_id: str
    spec: TrainSpec
    variant: str
    eval: dict
    rewards: np.ndarray | None = None  # training rewards per episode
    demos: int = 0  # expert-driven episodes at the start (default preset)

    @property
    def learned_rewards(self) -> np.ndarray:
        return self.rewards[self.demos:] if self.rewards is not None else np.array([])

    @property
    def final_reward(self) -> float | None:
        r = self.learned_rewards
        return float(moving_average(r)[-1]) if len(r) else None

    @property
    def converged_episode(self) -> int | None:
        r = self.learned_rewards
        c = convergence_episode(r, scale=training_ceiling(self.spec)) if len(r) else None
        return None if c is None else c + self.demos

    @property
    def train_rewards_last100(self) -> np.ndarray:
        return self.learned_rewards[-WINDOW:]

    def setting(self, k: int = 0) -> dict:
        return self.eval["settings"][k]


def training_ceiling(spec: TrainSpec) -> float:
    """The reward ceiling (:func:`hdrl_planner.bounds.reward_ceiling`) of the scenario and config the
    trial trains on: the reward scale of its convergence band (:mod:`.convergence`)."""
    return _ceiling(spec.scenario_ref(), spec.training_preset, tuple(spec.overrides))


@functools.lru_cache(maxsize=None)
def _ceiling(scenario_ref: str, training_preset: str, overrides: tuple[str, ...]) -> float:
    """The ceiling of the scenario; of a folder, the mean over its layouts (as in its eval.json)."""
    from ..bounds import reward_ceiling

    cfg = preset_config(training_preset, overrides)
    layouts = trial_layouts(scenario_ref, cfg)
    return float(np.mean([reward_ceiling(sc, cfg).reward for sc in layouts]))


def read_metrics_csv(path: Path, episodes: int | None = None) -> tuple[np.ndarray, int]:
    """A trial's training rewards per episode and how many of its first episodes the experts flew;
    a :class:`UsageError` naming the file where a reward is not a number or (given ``episodes``, the
    trial's planned count) rows are missing or extra: a truncated or hand-edited curve would
    otherwise give a wrong final average and convergence episode without a word."""
    from hdrl_interfaces.inputs import UsageError

    fix = "fix it, or delete its folder to train the trial again"
    with path.open() as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    if rows and "reward" not in reader.fieldnames:
        raise UsageError(f"{path}: no reward column; {fix}")
    rewards = np.empty(len(rows))
    for k, r in enumerate(rows):
        try:
            rewards[k] = float(r["reward"])
        except (TypeError, ValueError):  # TypeError: a short row (None)
            raise UsageError(f"{path}: line {k + 2}: reward {r['reward']!r} is not a number; {fix}") from None
    if episodes is not None and len(rows) != episodes:
        raise UsageError(f"{path}: {len(rows)} episodes, the trial trains {episodes}; {fix}")
    demos = 0
    for r in rows:
        if r.get("expert_driven") in ("1", "1.0"):
            demos += 1
        else:
            break
    return rewards, demos


def load_results(root: Path, plan: Plan, exp: Experiment) -> list[TrialResult]:
    out = []
    tags = {}
    for t in plan.trials.values():
        for u in t.uses:
            if u.experiment == exp.experiment:
                tags[t.trial_id] = u.variant
    for tid in plan.by_experiment[exp.experiment]:
        d = results_dir(root, exp.experiment, tid)
        if not (d / "eval.json").is_file():
            continue
        doc = read_eval_json(d / "eval.json")
        res = TrialResult(tid, plan.trials[tid].spec, tags[tid], doc)
        metrics = d / "metrics.csv"
        if not metrics.is_file():  # another experiment of the same trial may hold the curve
            for other in sorted((Path(root) / RESULTS_SUBDIR).glob(f"*/{tid}/metrics.csv")):
                metrics = other
                break
        if metrics.is_file():
            res.rewards, res.demos = read_metrics_csv(metrics, plan.trials[tid].spec.episodes)
        out.append(res)
    return out


# ---- aggregation -----------------------------------------------------------------------------------------
def _mean(values) -> float | None:
    v = [float(x) for x in values if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return float(np.mean(v)) if v else None


def _std(values) -> float | None:
    v = [float(x) for x in values if x is not None]
    return float(np.std(v)) if v else None


def setting_metric(res: TrialResult, k: int, metric: str) -> float | None:
    s = res.setting(k)
    lr = s.get("learned")
    if lr is None:
        return None
    if metric == "eval_reward":
        return lr["reward"]["mean"]
    if metric == "median_reward":
        return lr["reward"]["median"]
    if metric == "landed_rate":
        return lr["landed_rate"]
    if metric in ("collected_mb", "lost_mb", "collisions"):
        return lr[metric]["mean"]
    raise KeyError(metric)


def trial_metric(res: TrialResult, metric: str, k: int = 0) -> float | None:
    if metric == "final_reward":
        return res.final_reward
    if metric == "converged_episode":
        # a run that has not converged counts at its last episode, a lower bound on when it would
        # (censored): leaving it out would compare only the seeds that did converge
        c = res.converged_episode
        if c is None:
            return float(len(res.rewards)) if res.rewards is not None and len(res.rewards) else None
        return float(c)
    if metric == "train_median_reward":
        r = res.train_rewards_last100
        return float(np.median(r)) if len(r) else None
    return setting_metric(res, k, metric)


#: evaluation metric -> its per-episode statistics in eval.json ("learned")
_EPISODE_STATS = {"eval_reward": "reward", "median_reward": "reward", "collected_mb": "collected_mb",
                  "lost_mb": "lost_mb", "collisions": "collisions"}


def trial_noise(res: TrialResult, metric: str, k: int = 0) -> float | None:
    """The standard error of one trial's ``metric``, from the episodes behind it: a training metric
    over its last 100 training episodes, an evaluation metric over its evaluation episodes (eval.json
    keeps their population std).  A median's is :data:`MEDIAN_SE` times a mean's.  None where the
    metric has no episodes behind it (the convergence episode, the landed rate) or fewer than two."""
    median = metric in ("median_reward", "train_median_reward")
    if metric in ("final_reward", "train_median_reward"):
        r = res.train_rewards_last100
        if len(r) < 2:
            return None
        se = float(np.std(r, ddof=1)) / math.sqrt(len(r))
    elif metric in _EPISODE_STATS:
        lr = res.setting(k).get("learned")
        if lr is None or int(lr.get("episodes", 0)) < 2:
            return None
        se = float(lr[_EPISODE_STATS[metric]]["std"]) / math.sqrt(int(lr["episodes"]) - 1)
    else:
        return None
    return se * MEDIAN_SE if median else se


@dataclass
class Row:
    """One point of an experiment: training preset, algorithm, scenario, variant and setting,
    aggregated over the seeds that are done."""

    training_preset: str
    algo: str
    scenario: str
    variant: str
    setting: int
    x: float | None
    group: str
    results: list[TrialResult] = field(default_factory=list)

    def metric(self, name: str) -> float | None:
        return _mean(trial_metric(r, name, self.setting) for r in self.results)

    def values(self, name: str) -> list[float]:
        """The seeds' values of the metric (those that have one)."""
        return [v for v in (trial_metric(r, name, self.setting) for r in self.results) if v is not None]

    def metric_std(self, name: str) -> float | None:
        """The spread over the seeds (None for one seed)."""
        vals = self.values(name)
        return _std(vals) if len(vals) > 1 else None

    def noise(self, name: str) -> float | None:
        """The standard error of :meth:`metric`: over the seeds where two or more are done, else over
        the one trial's episodes (:func:`trial_noise`); None where neither exists."""
        vals = self.values(name)
        if len(vals) > 1:
            return float(np.std(vals, ddof=1)) / math.sqrt(len(vals))
        return trial_noise(self.results[0], name, self.setting) if len(self.results) == 1 else None

    def reference(self, policy: str, key: str = "reward", stat: str = "mean") -> float | None:
        vals = []
        for r in self.results:
            ref = r.setting(self.setting).get(policy)
            if ref is not None:
                vals.append(ref[key][stat] if isinstance(ref[key], dict) else ref[key])
        return _mean(vals)

    def ceiling(self) -> float | None:
        return _mean(r.setting(self.setting).get("ceiling") for r in self.results)


def rows_of(exp: Experiment, results: list[TrialResult]) -> list[Row]:
    rows: dict[tuple, Row] = {}
    settings = exp.evaluate.settings
    for res in results:
        v = exp.variant(res.variant)
        for k, s in enumerate(settings):
            if k >= len(res.eval["settings"]):
                continue
            x = s.x if s.x is not None else v.x
            group = s.group or v.group
            key = (res.spec.training_preset, res.spec.algo, res.spec.scenario, res.variant, k)
            row = rows.setdefault(key, Row(*key, x=x, group=group))
            row.results.append(res)
    return list(rows.values())


# ---- claims -------------------------------------------------------------------------------------------------
VERDICTS = {"yes": "holds", "no": "does not hold", "noise": "within the noise"}


def judge(advantage: float, band: float | None, ties_hold: bool = False) -> str:
    """One comparison of a claim: ``advantage`` is how far our value lies on the claim's side (a
    greater-than claim: a - b), ``band`` :data:`NOISE_Z` standard errors of it (None: no estimate).
    "yes" beyond the band on the claim's side, "no" beyond it on the other, "noise" inside it.
    Without an estimate, or with none needed (zero), the values decide as they are: a tie is "no",
    unless ``ties_hold`` (a lowest or highest value shared, a flat step of a monotone series)."""
    if not band:
        return "yes" if advantage > 0 or (ties_hold and advantage == 0) else "no"
    return "yes" if advantage > band else "no" if advantage < -band else "noise"


def _band(a: Row, b: Row, metric: str) -> float | None:
    """:data:`NOISE_Z` standard errors of the difference of two rows' metric (None: one has no estimate)."""
    sa, sb = a.noise(metric), b.noise(metric)
    return None if sa is None or sb is None else NOISE_Z * math.hypot(sa, sb)


def _worst(outcomes: list[str]) -> str:
    """The outcome of several comparisons: any contradicted beyond the noise, then any inside it."""
    return "no" if "no" in outcomes else "noise" if "noise" in outcomes else "yes"


def check_claim(claim: Claim, rows: list[Row], preset: str, labels: dict | None = None,
                exp: Experiment | None = None) -> tuple[str, str]:
    """(verdict, evidence): verdict one of holds, does not hold, within the noise, no data.  The
    comparisons of the order, lowest/highest and monotone checks go through :func:`judge`, with the
    rows' standard errors (:meth:`Row.noise`).  ``labels``: variant tag -> label.  A ``cost_ratio``
    claim needs no rows but the claim's experiment ``exp`` (:func:`check_cost_ratio`)."""
    if claim.check == "cost_ratio":
        return check_cost_ratio(claim, exp) if exp is not None else ("no data", "")
    labels = labels or {}
    rows = [r for r in rows if r.training_preset == preset]
    metric = claim.metric
    digits = 0 if metric == "converged_episode" else (2 if metric == "collisions" else 1)
    if not rows:
        return "no data", ""

    def pick(**kw):
        return [r for r in rows if all(getattr(r, k) == v for k, v in kw.items())]

    if claim.check == "landed":
        trs = [res for r in pick(algo=claim.algorithm) for res in r.results if "trace" in res.eval]
        if not trs:
            return "no data", ""
        ok = [res.eval["trace"]["landed"] and res.eval["trace"]["collisions"] == 0 for res in trs]
        ev = ", ".join(f"{ALGO_NAMES.get(res.spec.algo, res.spec.algo)} {_s(res.spec.scenario)}: {'landed' if res.eval['trace']['landed'] else 'did not land'}, "
                       f"{res.eval['trace']['collisions']} collisions" for res in trs)
        return ("holds" if all(ok) else "does not hold"), ev
    if claim.check in ("at_most", "below"):
        sel = pick(algo=claim.algorithm) if claim.algorithm else rows
        vals = [(r, r.metric(metric)) for r in sel]
        vals = [(r, v) for r, v in vals if v is not None]
        if not vals:
            return "no data", ""
        ok = all((v <= claim.value) if claim.check == "at_most" else (v < claim.value) for _, v in vals)
        ev = ", ".join(f"{_s(r.scenario)}{_xlabel(r)}: {_fmt(v, digits)}" for r, v in vals)
        return ("holds" if ok else "does not hold"), ev
    if claim.check == "order":
        pairs = []
        if claim.other_variant:
            a_rows = [r for r in rows if r.variant == claim.variant]
            for a in a_rows:
                b = [r for r in rows if r.variant == claim.other_variant and r.algo == a.algo
                     and r.scenario == a.scenario and r.setting == a.setting]
                if b:
                    pairs.append((a, b[0], labels.get(claim.variant, claim.variant),
                                  labels.get(claim.other_variant, claim.other_variant)))
        else:
            for a in pick(algo=claim.algorithm):
                b = [r for r in rows if r.algo == claim.other and r.variant == a.variant and r.scenario == a.scenario
                     and r.setting == a.setting]
                if b:
                    pairs.append((a, b[0], ALGO_NAMES.get(claim.algorithm, claim.algorithm),
                                  ALGO_NAMES.get(claim.other, claim.other)))
        evidence, outcomes = [], []
        for a, b, na, nb in pairs:
            va, vb = a.metric(metric), b.metric(metric)
            text = f"{na} {_fmt(va, digits)} vs {nb} {_fmt(vb, digits)}{_xlabel(a)}"
            if va is not None and vb is not None:
                band = _band(a, b, metric)
                outcomes.append(judge(va - vb if claim.direction == "greater" else vb - va, band))
                text += ", equal" if va == vb and not band else _noise_note(outcomes[-1], band, digits)
            if metric == "converged_episode":
                text += _not_converged_note([(na, a), (nb, b)])
            evidence.append(text)
        if not outcomes:
            return "no data", "; ".join(evidence)
        return VERDICTS[_worst(outcomes)], "; ".join(evidence)
    if claim.check in ("lowest", "highest"):
        outcomes, evidence = [], []
        keys = sorted({(r.scenario, r.variant, r.setting) for r in rows}, key=str)
        for key in keys:
            group = {r.algo: r for r in rows if (r.scenario, r.variant, r.setting) == key}
            vals = {a: r.metric(metric) for a, r in group.items()}
            vals = {a: v for a, v in vals.items() if v is not None}
            if claim.algorithm not in vals or len(vals) < 2:
                continue
            mine, sign = group[claim.algorithm], (-1.0 if claim.check == "lowest" else 1.0)
            # ours against every other algorithm of the group; the group's outcome is the worst of them
            each = [judge(sign * (vals[claim.algorithm] - v), _band(mine, group[a], metric), ties_hold=True)
                    for a, v in vals.items() if a != claim.algorithm]
            outcomes.append(_worst(each))
            evidence.append(", ".join(f"{ALGO_NAMES.get(a, a)} {_fmt(v, digits)}" for a, v in vals.items())
                            + _xlabel(next(iter(group.values()))) + _noise_note(outcomes[-1], None, digits))
        if not outcomes:
            return "no data", ""
        return VERDICTS[_worst(outcomes)], "; ".join(evidence)
    if claim.check == "monotone":
        algos = [claim.algorithm] if claim.algorithm else sorted({r.algo for r in rows})
        outcomes, evidence = [], []
        sign = 1.0 if claim.direction == "increasing" else -1.0
        for algo in algos:
            for scenario in sorted({r.scenario for r in rows}):
                sel = [r for r in rows if r.algo == algo and r.scenario == scenario and r.x is not None
                       and (not claim.group or r.group in (claim.group, ""))]
                pts = sorted(((r.x, r.metric(metric), r) for r in sel if r.metric(metric) is not None),
                             key=lambda p: p[:2])
                if len(pts) < 2:
                    continue
                # no step may go the other way beyond the noise, and the ends must differ beyond it
                steps = [judge(sign * (b[1] - a[1]), _band(a[2], b[2], metric), ties_hold=True)
                         for a, b in zip(pts, pts[1:])]
                ends = judge(sign * (pts[-1][1] - pts[0][1]), _band(pts[0][2], pts[-1][2], metric))
                outcomes.append("no" if "no" in steps else ends)
                evidence.append(f"{ALGO_NAMES.get(algo, algo)}: " + ", ".join(f"{x:g}: {_fmt(y, digits)}" for x, y, _ in pts)
                                + _noise_note(outcomes[-1], None, digits))
        if not outcomes:
            return "no data", ""
        return VERDICTS[_worst(outcomes)], "; ".join(evidence)
    return "no data", ""  # pragma: no cover - the spec validates the check names


def _noise_note(outcome: str, band: float | None, digits: int) -> str:
    """The evidence's mark of a comparison inside the noise (with the band, where one difference)."""
    if outcome != "noise":
        return ""
    return f", within the noise (± {_fmt(band, max(digits, 1))})" if band is not None else ", within the noise"


def _s(scenario: str) -> str:
    """A scenario in a claim's evidence: ``s1`` for a built-in one, a file's stem."""
    name = scenario_name(scenario)
    return f"s{name}" if name == scenario else name


def _xlabel(r: Row) -> str:
    return f" (x = {r.x:g})" if r.x is not None else ""


# ---- figures -------------------------------------------------------------------------------------------------
def _plt():
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _presets(results: list[TrialResult], exp: Experiment) -> list[str]:
    have = {r.spec.training_preset for r in results}
    return [p for p in exp.train.training_presets if p in have]


def _row_presets(exp: Experiment, rows: list[Row]) -> list[str]:
    """The experiment's training presets that have rows, in the experiment's order."""
    return [p for p in exp.train.training_presets if any(r.training_preset == p for r in rows)]


def _panels(exp: Experiment, rows: list[Row], height: float):
    """(figure, [(axes, preset), ...]): one panel per training preset that has rows; None when none has."""
    presets = _row_presets(exp, rows)
    if not presets:
        return None
    fig, axes = _plt().subplots(1, len(presets), figsize=(7 * len(presets), height), squeeze=False)
    return fig, list(zip(axes[0], presets))


def _finish(fig, panels, exp: Experiment, out: Path, legend_below: bool = False) -> Path:
    """Title and legend on every panel (``legend_below``: under the axes, for bars that fill them),
    then the experiment's PNG."""
    for ax, preset in panels:
        ax.set_title(PRESET_NAMES[preset], fontsize=9)
        if legend_below:
            ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.32), ncol=3)
        else:
            ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / f"{exp.experiment}.png")


def _nan(v: float | None) -> float:
    """A value for matplotlib: None (no value, or one seed's spread) as NaN, which draws nothing."""
    return np.nan if v is None else v


def _ref_lines(ax, rows: list[Row], key: str = "reward", ceiling: bool = True, horizontal: bool = True) -> None:
    for name, style in (("greedy", "--"), ("oracle", ":")):
        v = _mean(r.reference(name, key) for r in rows)
        if v is not None:
            ax.axhline(v, color=COLOURS[name], ls=style, lw=1, label=f"{name} ({v:.1f})")
    if ceiling:
        c = _mean(r.ceiling() for r in rows)
        if c is not None:
            ax.axhline(c, color="tab:purple", ls="-.", lw=1, label=f"ceiling ({c:.1f})")


def fig_curves(exp: Experiment, results: list[TrialResult], rows: list[Row], out: Path) -> Path | None:
    presets = _presets(results, exp)
    if not presets or not any(r.rewards is not None for r in results):
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, len(presets), figsize=(7.5 * len(presets), 4.8), squeeze=False)
    for ax, preset in zip(axes[0], presets):
        for algo in exp.train.algorithms:
            mine = [r for r in results if r.spec.training_preset == preset and r.spec.algo == algo
                    and r.rewards is not None and len(r.rewards)]
            if not mine:
                continue
            n = min(len(r.rewards) for r in mine)
            ma = np.stack([moving_average(r.rewards[:n]) for r in mine])
            x = np.arange(1, n + 1)
            mean, std = ma.mean(0), ma.std(0)
            ax.plot(x, mean, color=COLOURS.get(algo), label=f"{ALGO_NAMES[algo]} ({len(mine)} seed{'s' * (len(mine) > 1)})")
            if len(mine) > 1:
                ax.fill_between(x, mean - 0.5 * std, mean + 0.5 * std, color=COLOURS.get(algo), alpha=0.2)
        _ref_lines(ax, [r for r in rows if r.training_preset == preset])
        for v in exp.paper.values:
            if v.reward is not None and v.algorithm:
                ax.plot([v.converged[0] if v.converged else 0], [v.reward], marker="*", ms=10,
                        color=COLOURS.get(v.algorithm), ls="none")
        ax.set_xlabel("episode")
        ax.set_ylabel(f"training reward ({WINDOW}-episode moving average)")
        ax.set_title(PRESET_NAMES[preset] + "  (* paper: reward at the start of its convergence range)", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / f"{exp.experiment}.png")


def fig_trajectories(exp: Experiment, results: list[TrialResult], out: Path) -> list[Path]:
    from ..plotting import draw_map

    plt = _plt()
    paths = []
    for preset in _presets(results, exp):
        mine = [r for r in results if r.spec.training_preset == preset and "trace" in r.eval]
        mine.sort(key=lambda r: (exp.train.algorithms.index(r.spec.algo), r.spec.scenario))
        if not mine:
            continue
        fig, axes = plt.subplots(len(mine), 3, figsize=(16, 4.6 * len(mine)), squeeze=False,
                                 gridspec_kw={"width_ratios": [1, 1.3, 1.4]})
        for row_axes, res in zip(axes, mine):
            tr = res.eval["trace"]
            sc = trial_layouts(res.spec.scenario_ref())[0]  # a folder's trace flies its first layout
            draw_map(row_axes[0], sc.world, sc.node_cells, sc.jammer_cells, np.asarray(tr["cells"]))
            row_axes[0].set_title(f"{ALGO_NAMES[res.spec.algo]}, scenario {scenario_name(res.spec.scenario)}: trajectory",
                                  fontsize=9)
            cum = np.asarray(tr["cumulative_collected_mb"])
            if cum.size:
                for i in range(cum.shape[1]):
                    row_axes[1].plot(np.arange(1, cum.shape[0] + 1), cum[:, i], label=f"node {i + 1}")
            row_axes[1].set_xlabel("communication slot")
            row_axes[1].set_ylabel("cumulative data collected (Mb)")
            row_axes[1].legend(fontsize=7)
            row_axes[1].set_title(f"reward {tr['reward']:.1f}, collected {tr['collected_mb']:.1f} Mb, "
                                  f"{'landed' if tr['landed'] else 'did not land'}, {tr['collisions']} collisions",
                                  fontsize=9)
            means = np.asarray(tr["bandwidth_ratio_block"])
            if means.size:
                bottom = np.zeros(means.shape[0])
                x = np.arange(means.shape[0]) * tr["block"]
                for i in range(means.shape[1]):
                    row_axes[2].bar(x, means[:, i], width=tr["block"] * 0.9, bottom=bottom, align="edge",
                                    label=f"node {i + 1}")
                    bottom += means[:, i]
            row_axes[2].set_ylim(0, 1)
            row_axes[2].set_xlabel(f"communication slot (mean over every {tr['block']})")
            row_axes[2].set_ylabel("bandwidth ratio")
            row_axes[2].legend(fontsize=6, ncol=2)
        fig.suptitle(f"{exp.paper_item}: {PRESET_NAMES[preset]}")
        fig.tight_layout()
        paths.append(_save(fig, out / f"{exp.experiment}-{preset}.png"))
    return paths


def fig_xy(exp: Experiment, rows: list[Row], metric: str, ylabel: str, out: Path, ref_key: str,
           xlabel: str, bound=None) -> Path | None:
    if (made := _panels(exp, rows, 4.5)) is None:
        return None
    fig, panels = made
    for ax, preset in panels:
        mine = [r for r in rows if r.training_preset == preset and r.x is not None]
        for algo in exp.train.algorithms:
            pts = sorted(((r.x, r.metric(metric), r.metric_std(metric)) for r in mine if r.algo == algo
                          and r.metric(metric) is not None), key=lambda p: p[0])
            if pts:
                xs, ys, es = zip(*pts)
                ax.errorbar(xs, ys, yerr=[_nan(e) for e in es], marker="o", capsize=3, color=COLOURS.get(algo),
                            label=ALGO_NAMES[algo])
        for name, style in (("greedy", "--"), ("oracle", ":")):
            by_x: dict[float, list] = {}
            for r in mine:
                v = r.reference(name, ref_key)
                if v is not None:
                    by_x.setdefault(r.x, []).append(v)
            if by_x:
                xs = sorted(by_x)
                ax.plot(xs, [np.mean(by_x[x]) for x in xs], ls=style, color=COLOURS[name], label=name)
        if bound is not None:
            bx = sorted({r.x for r in mine})
            bv = [bound(preset, x) for x in bx]
            if any(v is not None for v in bv):
                ax.plot(bx, bv, ls="-.", color="tab:purple", label="data bound of the ceiling")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
    return _finish(fig, panels, exp, out)


def fig_collisions(exp: Experiment, rows: list[Row], out: Path) -> Path | None:
    if (made := _panels(exp, rows, 4.2)) is None:
        return None
    fig, panels = made
    scenarios = list(exp.train.scenarios)
    width = 0.8 / max(len(exp.train.algorithms), 1)
    for ax, preset in panels:
        top = 0.0
        for k, algo in enumerate(exp.train.algorithms):
            ys = []
            for s in scenarios:
                r = [row for row in rows if row.training_preset == preset and row.algo == algo and row.scenario == s]
                ys.append(r[0].metric("collisions") if r and r[0].metric("collisions") is not None else np.nan)
            bars = ax.bar(np.arange(len(scenarios)) + k * width, ys, width=width, color=COLOURS.get(algo),
                          label=ALGO_NAMES[algo])
            ax.bar_label(bars, labels=["" if np.isnan(y) else f"{y:.2g}" for y in ys], fontsize=6)  # 0 shows too
            top = max([top] + [y for y in ys if not np.isnan(y)])
        ax.set_ylim(0, max(1.0, 1.15 * top))  # at least the paper's "fewer than 1 collision" in view
        ax.set_xticks(np.arange(len(scenarios)) + width * (len(exp.train.algorithms) - 1) / 2)
        ax.set_xticklabels([f"scenario {scenario_name(s)}" for s in scenarios])
        ax.set_ylabel("mean collisions per test episode")
    return _finish(fig, panels, exp, out)


def fig_hidden(exp: Experiment, rows: list[Row], out: Path) -> Path | None:
    if (made := _panels(exp, rows, 4.2)) is None:
        return None
    fig, panels = made
    for ax, preset in panels:
        for algo in exp.train.algorithms:
            pts = sorted((r.x, r.metric("final_reward"), _nan(r.metric_std("final_reward"))) for r in rows
                         if r.training_preset == preset and r.algo == algo and r.metric("final_reward") is not None)
            if pts:
                xs, ys, es = zip(*pts)
                ax.errorbar(xs, ys, yerr=es, marker="o", capsize=3, color=COLOURS.get(algo),
                            label=f"{ALGO_NAMES[algo]} (ours, ± std over seeds)")
            paper = sorted((exp.variant(v.variant).x, v.reward) for v in exp.paper.values
                           if v.algorithm == algo and v.reward is not None and v.variant)
            if paper:
                ax.plot(*zip(*paper), marker="*", ls=":", color=COLOURS.get(algo), label=f"{ALGO_NAMES[algo]} (paper)")
        _ref_lines(ax, [r for r in rows if r.training_preset == preset])
        ax.set_xscale("log", base=2)
        sizes = sorted({v.x for v in exp.train.variants if v.x is not None})
        ax.set_xticks(sizes, [f"{x:g}" for x in sizes])  # 128 ... 1024, not 2^7 ... 2^10
        ax.minorticks_off()
        ax.set_xlabel("hidden layer size")
        ax.set_ylabel("final 100-episode average training reward")
    return _finish(fig, panels, exp, out)


def fig_ablation(exp: Experiment, rows: list[Row], out: Path) -> Path | None:
    if (made := _panels(exp, rows, 5.0)) is None:
        return None
    fig, panels = made
    tags = [v.tag for v in exp.train.variants]
    for ax, preset in panels:
        ours, spread = [], []
        for t in tags:
            r = [row for row in rows if row.training_preset == preset and row.variant == t]
            ours.append(_nan(r[0].metric("final_reward") if r else None))
            spread.append(_nan(r[0].metric_std("final_reward") if r else None))
        paper = {v.variant: v.reward for v in exp.paper.values if v.reward is not None}
        x = np.arange(len(tags))
        ax.bar(x - 0.2, ours, width=0.4, yerr=spread, capsize=3, color="tab:red",
               label="ours (final 100-episode average, ± std over seeds)")
        ax.bar(x + 0.2, [paper.get(t, np.nan) for t in tags], width=0.4, color="0.6", label="paper")
        _ref_lines(ax, [r for r in rows if r.training_preset == preset])
        ax.set_xticks(x)
        ax.set_xticklabels([exp.variant(t).label for t in tags], rotation=30, ha="right", fontsize=7)
        ax.set_ylabel("average reward")
    return _finish(fig, panels, exp, out, legend_below=True)


def fig_robustness(exp: Experiment, rows: list[Row], out: Path) -> Path | None:
    presets = _row_presets(exp, rows)
    groups = [g for g in ("csi", "inf") if any(v.group == g for v in exp.train.variants)]
    if not presets or not groups:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(presets), len(groups), figsize=(7 * len(groups), 4.3 * len(presets)), squeeze=False)
    titles = {"csi": "Delta_CSI (dB)", "inf": "Delta_INF"}
    for i, preset in enumerate(presets):
        for j, g in enumerate(groups):
            ax = axes[i][j]
            mine = sorted((r for r in rows if r.training_preset == preset and r.group in (g, "") and r.x is not None),
                          key=lambda r: r.x)
            data, labels, pos, colours = [], [], [], []
            for k, r in enumerate(mine):
                train = np.concatenate([res.train_rewards_last100 for res in r.results]) if r.results else np.array([])
                ev = [np.asarray(res.setting(r.setting)["learned"].get("per_episode_reward", []))
                      for res in r.results if "learned" in res.setting(r.setting)]
                ev = np.concatenate(ev) if ev else np.array([])
                for offset, values, colour in ((-0.18, train, "tab:red"), (0.18, ev, "tab:cyan")):
                    if len(values):
                        data.append(values)
                        pos.append(k + offset)
                        colours.append(colour)
                labels.append(f"{r.x:g}")
            if data:
                bp = ax.boxplot(data, positions=pos, widths=0.3, patch_artist=True, showfliers=True)
                for patch, colour in zip(bp["boxes"], colours):
                    patch.set_facecolor(colour)
            for name, style in (("greedy", "_"), ("oracle", "x")):
                ys = [r.reference(name, "reward", "median") for r in mine]
                ax.plot(range(len(mine)), [np.nan if y is None else y for y in ys], ls="none", marker=style,
                        ms=12, color=COLOURS[name], label=f"{name} (median)")
            ax.set_xticks(range(len(mine)))
            ax.set_xticklabels(labels)
            ax.set_xlabel(titles[g])
            ax.set_ylabel("episode reward")
            ax.set_title(f"{PRESET_NAMES[preset]}: red = last {WINDOW} training episodes, cyan = evaluation "
                         "episodes", fontsize=8)
            ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / f"{exp.experiment}.png")


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


# ---- tables ---------------------------------------------------------------------------------------------------
def _ms(mean: float | None, std: float | None, digits: int = 1) -> str:
    if mean is None:
        return "-"
    return f"{mean:.{digits}f}" + (f" ± {std:.{digits}f}" if std is not None else "")


def _bytes_range(results: list[TrialResult]) -> str:
    """The actors.pt sizes of the seeds, as a range: their files differ by a few bytes of metadata."""
    return _range([res.eval["actors_bytes"] for res in results if res.eval.get("actors_bytes")])


def _not_converged_note(named_rows: list[tuple[str, Row]]) -> str:
    """``, not converged (counted at their last episode): TBH-DDPG 3 of 5 seeds, TBJN-DDPG 2 of 5``
    where any are."""
    parts = []
    for name, row in named_rows:
        n_not = sum(res.converged_episode is None for res in row.results)
        if n_not:
            parts.append(f"{name} {n_not} of {len(row.results)}" + (" seeds" if not parts else ""))
    return f", not converged (counted at their last episode): {', '.join(parts)}" if parts else ""


def _range(values: list[int | None]) -> str:
    v = [int(x) for x in values if x is not None]
    n_none = sum(1 for x in values if x is None)
    if not v:
        return "not converged" if values else "-"
    text = f"{min(v)}" if min(v) == max(v) else f"{min(v)}-{max(v)}"
    return text + (f" ({n_none} not converged)" if n_none else "")


def _vs_range(results: list[TrialResult], paper: tuple[int, ...]) -> str:
    """Our mean convergence episode against the paper's range (a run not converged at its last episode)."""
    v = [x for x in (trial_metric(res, "converged_episode") for res in results) if x is not None]
    if not paper or not v:
        return ""
    m = float(np.mean(v))
    if m < paper[0]:
        return "earlier"
    if m > paper[1]:
        return "later"
    return "inside"


def _paper_value(exp: Experiment, algo: str = "", variant: str = ""):
    for v in exp.paper.values:
        if (not v.algorithm or v.algorithm == algo) and (not v.variant or v.variant == variant):
            return v
    return None


def _refs_text(row: Row | None, key: str = "reward") -> tuple[str, str, str]:
    if row is None:
        return "-", "-", "-"
    return _fmt(row.reference("greedy", key)), _fmt(row.reference("oracle", key)), _fmt(row.ceiling())


def table_curves(exp: Experiment, rows: list[Row]) -> list[str]:
    lines = [f"| training preset | algorithm | seeds | final MA{WINDOW} (mean ± std) | converged at (range over seeds) | "
             "vs paper's range | noise-free eval reward | landed | greedy | oracle | ceiling | paper reward | paper range |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for preset in exp.train.training_presets:
        for algo in exp.train.algorithms:
            r = [row for row in rows if row.training_preset == preset and row.algo == algo and row.setting == 0]
            if not r:
                continue
            row = r[0]
            convs = [res.converged_episode for res in row.results]
            pv = _paper_value(exp, algo, row.variant)
            g, o, c = _refs_text(row)
            lines.append(
                f"| {preset} | {ALGO_NAMES[algo]} | {len(row.results)} | "
                f"{_ms(row.metric('final_reward'), row.metric_std('final_reward'))} | {_range(convs)} | "
                f"{_vs_range(row.results, pv.converged if pv else ())} | {_fmt(row.metric('eval_reward'))} | "
                f"{_pct(row.metric('landed_rate'))} | {g} | {o} | {c} | "
                f"{_fmt(pv.reward, 2) if pv and pv.reward is not None else (pv.text if pv else '-')} | "
                f"{'-'.join(map(str, pv.converged)) if pv and pv.converged else '-'} |")
    return lines


def table_settings(exp: Experiment, rows: list[Row], metric: str, label: str, ref_key: str) -> list[str]:
    lines = [f"| training preset | algorithm | scenario | setting | seeds | {label} (mean ± std over seeds) | "
             f"reward | landed | greedy {label} | oracle {label} |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for preset in exp.train.training_presets:
        for algo in exp.train.algorithms:
            mine = sorted((r for r in rows if r.training_preset == preset and r.algo == algo),
                          key=lambda r: (r.scenario, r.x if r.x is not None else -1, r.setting))
            for row in mine:
                label_txt = exp.evaluate.settings[row.setting].label if len(exp.evaluate.settings) > 1 else (
                    exp.variant(row.variant).label or exp.evaluate.settings[row.setting].label)
                lines.append(f"| {preset} | {ALGO_NAMES[algo]} | {scenario_name(row.scenario)} | {label_txt} | {len(row.results)} | "
                             f"{_ms(row.metric(metric), row.metric_std(metric), 2)} | {_fmt(row.metric('eval_reward'))} | "
                             f"{_pct(row.metric('landed_rate'))} | {_fmt(row.reference('greedy', ref_key), 2)} | "
                             f"{_fmt(row.reference('oracle', ref_key), 2)} |")
    return lines


def table_trajectories(exp: Experiment, results: list[TrialResult], rows: list[Row]) -> list[str]:
    lines = ["| training preset | algorithm | scenario | traced reward | collected Mb | landed | collisions | "
             "eval reward (mean) | greedy | oracle | ceiling |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for res in sorted(results, key=lambda r: (r.spec.training_preset, exp.train.algorithms.index(r.spec.algo),
                                              r.spec.scenario)):
        tr = res.eval.get("trace")
        if not tr:
            continue
        row = next((r for r in rows if res in r.results), None)
        g, o, c = _refs_text(row)
        lines.append(f"| {res.spec.training_preset} | {ALGO_NAMES[res.spec.algo]} | {scenario_name(res.spec.scenario)} | "
                     f"{tr['reward']:.1f} | {tr['collected_mb']:.1f} | {'yes' if tr['landed'] else 'no'} | "
                     f"{tr['collisions']} | {_fmt(row.metric('eval_reward') if row else None)} | {g} | {o} | {c} |")
    return lines


@functools.lru_cache(maxsize=None)
def paper_cost(algo: str, hidden: int) -> dict:
    """:func:`hdrl_planner.learning.cost.cost_table`'s row of ``algo`` at ``hidden`` at the paper's input
    sizes, checkpoint bytes included (cached: the networks are built to be counted)."""
    from ..learning.cost import cost_table

    return cost_table(paper_dims=True, hidden_sizes=(hidden,), algorithms=(algo,), measure_saved=False,
                      measure_checkpoint=True)[0]


def check_cost_ratio(claim: Claim, exp: Experiment) -> tuple[str, str]:
    """(verdict, evidence) of a ``cost_ratio`` claim: our cost ``metric`` of ``other`` at
    ``other_variant`` over that of ``algorithm`` at ``variant``, against the same ratio of the paper's
    own values (its saved-size or FLOP column); "holds" within :data:`COST_RATIO_TOLERANCE`."""
    column = COST_PAPER_COLUMN[claim.metric]
    ours, paper, text = [], [], []
    for algo, tag in ((claim.algorithm, claim.variant), (claim.other, claim.other_variant)):
        v = exp.variant(tag)
        ours.append(paper_cost(algo, int(v.x))[claim.metric])
        paper.append(getattr(next(p for p in exp.paper.values if p.algorithm == algo and p.variant == tag), column))
        text.append(f"{ALGO_NAMES.get(algo, algo)} ({v.label or tag}) {ours[-1]:,}")
    mine, theirs = ours[1] / ours[0], paper[1] / paper[0]
    ok = abs(mine / theirs - 1) <= COST_RATIO_TOLERANCE
    unit = " bytes" if claim.metric == "checkpoint_bytes" else ""
    return (VERDICTS["yes" if ok else "no"],
            f"{text[0]} vs {text[1]}{unit}: {1 - 1 / mine:.2%} less, {mine:.2f} times smaller; the paper's values: "
            f"{1 - 1 / theirs:.2%} less, {theirs:.2f} times smaller")


def table_hidden(exp: Experiment, rows: list[Row], results: list[TrialResult]) -> list[str]:
    from ..learning.cost import PAPER_DIMS

    algos = list(exp.train.algorithms)
    sizes = sorted({int(v.x) for v in exp.train.variants if v.x is not None}, reverse=True)
    lines = [f"Cost columns at the paper's input sizes ({PAPER_DIMS['upper']} upper / {PAPER_DIMS['lower']} lower features; "
             "`hdrl_planner.learning.cost`): checkpoint bytes of the online and target networks and Adam "
             "moments (the paper's \"saved network size (bit)\", see the notes) and actor multiply-accumulates "
             "per flight period.", "",
             "| algorithm | hidden | checkpoint bytes (ours) | paper saved size | ratio | actor FLOPs (ours) | "
             "paper FLOPs | equal |", "|---|---|---|---|---|---|---|---|"]
    for algo in algos:
        for h in sizes:
            c = paper_cost(algo, h)
            pv = next((v for v in exp.paper.values if v.algorithm == algo and v.variant and exp.variant(v.variant).x == h), None)
            ratio = f"{c['checkpoint_bytes'] / pv.saved_size:.3f}" if pv and pv.saved_size else "-"
            eq = "yes" if pv and pv.actor_flops == c["actor_flops"] else ("no" if pv and pv.actor_flops else "-")
            lines.append(f"| {ALGO_NAMES[algo]} | {h} | {c['checkpoint_bytes']:,} | "
                         f"{f'{pv.saved_size:,}' if pv and pv.saved_size else '-'} | {ratio} | {c['actor_flops']:,} | "
                         f"{f'{pv.actor_flops:,}' if pv and pv.actor_flops else '-'} | {eq} |")
    lines += ["", f"Training results (scenario {', '.join(scenario_name(s) for s in exp.train.scenarios)}):", "",
              f"| training preset | algorithm | hidden | seeds | final MA{WINDOW} (ours) | paper reward | noise-free eval | "
              "converged at (ours) | paper range | vs paper | actors.pt bytes | input sizes (ours) | greedy | oracle | ceiling |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for preset in exp.train.training_presets:
        for algo in algos:
            for v in sorted(exp.train.variants, key=lambda v: -(v.x or 0)):
                r = [row for row in rows if row.training_preset == preset and row.algo == algo and row.variant == v.tag]
                if not r:
                    continue
                row = r[0]
                pv = next((p for p in exp.paper.values if p.algorithm == algo and p.variant == v.tag), None)
                convs = [res.converged_episode for res in row.results]
                dims = row.results[0].eval.get("dims") or {}
                size = _bytes_range(row.results)
                g, o, c = _refs_text(row)
                lines.append(f"| {preset} | {ALGO_NAMES[algo]} | {v.label} | {len(row.results)} | "
                             f"{_ms(row.metric('final_reward'), row.metric_std('final_reward'))} | "
                             f"{_fmt(pv.reward, 2) if pv else '-'} | {_fmt(row.metric('eval_reward'))} | {_range(convs)} | "
                             f"{'-'.join(map(str, pv.converged)) if pv and pv.converged else '-'} | "
                             f"{_vs_range(row.results, pv.converged if pv else ())} | {size} | "
                             f"{dims.get('upper_in', '-')} / {dims.get('lower_in', '-')} | {g} | {o} | {c} |")
    return lines


def table_ablation(exp: Experiment, rows: list[Row]) -> list[str]:
    lines = [f"| training preset | row | overrides | seeds | final MA{WINDOW} (ours) | paper reward | noise-free eval | "
             "converged at (ours) | paper range | vs paper | greedy | oracle | ceiling |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for preset in exp.train.training_presets:
        for v in exp.train.variants:
            r = [row for row in rows if row.training_preset == preset and row.variant == v.tag]
            if not r:
                continue
            row = r[0]
            pv = next((p for p in exp.paper.values if p.variant == v.tag), None)
            convs = [res.converged_episode for res in row.results]
            g, o, c = _refs_text(row)
            lines.append(f"| {preset} | {v.label} | {', '.join(f'`{o}`' for o in v.overrides) or '(the preset)'} | "
                         f"{len(row.results)} | {_ms(row.metric('final_reward'), row.metric_std('final_reward'))} | "
                         f"{_fmt(pv.reward, 2) if pv else '-'} | {_fmt(row.metric('eval_reward'))} | {_range(convs)} | "
                         f"{'-'.join(map(str, pv.converged)) if pv and pv.converged else '-'} | "
                         f"{_vs_range(row.results, pv.converged if pv else ())} | {g} | {o} | {c} |")
    return lines


def table_robustness(exp: Experiment, rows: list[Row]) -> list[str]:
    lines = [f"| training preset | condition | training: median of the last {WINDOW} episodes | IQR | evaluation median | "
             "evaluation mean ± std | greedy median | oracle median | ceiling |", "|---|---|---|---|---|---|---|---|---|"]
    for preset in exp.train.training_presets:
        for v in exp.train.variants:
            r = [row for row in rows if row.training_preset == preset and row.variant == v.tag]
            if not r:
                continue
            row = r[0]
            train = np.concatenate([res.train_rewards_last100 for res in row.results]) if row.results else np.array([])
            iqr = f"{np.percentile(train, 25):.1f} .. {np.percentile(train, 75):.1f}" if len(train) else "-"
            label = {"csi": "Delta_CSI = ", "inf": "Delta_INF = ", "": "no perturbation: "}[v.group] + v.label
            lines.append(f"| {preset} | {label} | {_fmt(float(np.median(train)) if len(train) else None)} | {iqr} | "
                         f"{_fmt(row.metric('median_reward'))} | "
                         f"{_ms(row.metric('eval_reward'), _mean(res.setting(0)['learned']['reward']['std'] for res in row.results if 'learned' in res.setting(0)))} | "
                         f"{_fmt(row.reference('greedy', 'reward', 'median'))} | "
                         f"{_fmt(row.reference('oracle', 'reward', 'median'))} | {_fmt(row.ceiling())} |")
    return lines


# ---- the document ----------------------------------------------------------------------------------------------
#: What a stale result is, where the report counts some.
STALE_NOTE = ("**Stale results** were trained by an earlier version of their training preset (the default preset "
              "changes as the learner improves; each result records the SHA-256 of the preset file that trained "
              "it). They are drawn and counted apart until `hdrl reproduce --run` trains them again.")


def choose_preset(root: Path, plans: dict[str, Plan], exp: Experiment, want: str) -> str:
    if want in plans:
        return want
    full = plans["full"].by_experiment[exp.experiment]
    return "full" if any(is_done(root, exp.experiment, t) for t in full) else "quick"


def shown_presets(root: Path, plans: dict[str, Plan], exp: Experiment, want: str) -> dict[str, str]:
    """Per training preset, the reproduction preset whose results are shown: ``want`` when it names
    one; else (``auto``) ``full`` where that training preset has a full result and ``quick`` where it
    has none yet, so that one half of an experiment reaching the full counts does not hide the other."""
    if want in plans:
        return {tp: want for tp in exp.train.training_presets}
    full = plans["full"]
    out = {}
    for tp in exp.train.training_presets:
        ids = [t for t in full.by_experiment[exp.experiment] if full.trials[t].spec.training_preset == tp]
        out[tp] = "full" if any(is_done(root, exp.experiment, t) for t in ids) else "quick"
    return out


def _node_bound(exp: Experiment, plan: Plan):
    """Fig. 11's data bound (the ceiling's collectable data) per (training preset, node count)."""
    from hdrl_interfaces.config import load_config

    from ..bounds import reward_ceiling

    cache: dict = {}

    def bound(preset: str, x: float):
        key = (preset, x)
        if key not in cache:
            spec = next((t.spec for t in plan.trials.values() if t.spec.training_preset == preset
                         and any(u.experiment == exp.experiment and exp.variant(u.variant).x == x for u in t.uses)), None)
            if spec is None:
                cache[key] = None
            else:
                cfg = load_config(None, spec.config_overrides())
                cache[key] = float(np.mean([reward_ceiling(sc, cfg, sc.start_cell).data_bound_land_mb
                                            for sc in trial_layouts(spec.scenario_ref(), cfg)]))
        return cache[key]

    return bound


def experiment_section(root: Path, exp: Experiment, plans: dict[str, Plan], want: str,
                       findings: Findings | None = None) -> list[str]:
    """The experiment's section of REPRODUCTION.md; its claims' verdicts and its rows go to ``findings``."""
    preset = choose_preset(root, plans, exp, want)
    plan = plans[preset]
    shown = shown_presets(root, plans, exp, want)
    results = [r for tp, rp in shown.items() for r in load_results(root, plans[rp], exp) if r.spec.training_preset == tp]
    ids = [t for tp, rp in shown.items() for t in plans[rp].by_experiment[exp.experiment]
           if plans[rp].trials[t].spec.training_preset == tp]
    counts = {p: done_counts(root, pl, exp.experiment) for p, pl in plans.items()}
    lines = [f"## {exp.paper_item}: {exp.title}", "", exp.description.strip(), ""]
    t = exp.train
    lines.append(f"Runs: {', '.join(ALGO_NAMES.get(a, a) for a in t.algorithms)} on scenario"
                 f"{'s' if len(t.scenarios) > 1 else ''} {', '.join(scenario_name(s) for s in t.scenarios)}; training presets "
                 f"{', '.join(t.training_presets)}"
                 + (f"; variants {', '.join(v.label or v.tag for v in t.variants)}" if len(t.variants) > 1 else "")
                 + (f"; `--set {' '.join(t.overrides)}`" if t.overrides else "") + ". "
                 + "; ".join(f"`{p}`: {len(pl.by_experiment[exp.experiment])} trials "
                             f"(seed{'s' if len(exp.preset(p).seeds) > 1 else ''} {', '.join(str(s) for s in exp.preset(p).seeds)}, "
                             f"{_episodes_text(exp, p)} episodes, {exp.evaluate.episodes_for(p)} evaluation episodes per setting)"
                             for p, pl in plans.items()) + ".")
    lines.append("")
    done = len(results)
    lines.append("Status: " + ", ".join(f"`{p}` {d} of {n} trials done" + (f" ({k} more stale)" if k else "")
                                        for p, (d, k, n) in counts.items())
                 + ". Shown: " + (f"`{preset}`" if len(set(shown.values())) == 1 else
                                  ", ".join(f"`{rp}` for the {tp} preset" + (" (no `full` result yet)" if rp == "quick" else "")
                                            for tp, rp in shown.items())) + ".")
    stale = sum(is_stale(root, exp.experiment, r.trial_id, r.spec.training_preset) for r in results)
    if stale:
        lines += ["", f"{STALE_NOTE} Here: {stale} of the {len(results)} results shown."]
    lines.append("")
    if not results:
        lines += [f"**Not run yet ({done} of {len(ids)} trials).** `hdrl reproduce --run --preset {preset} "
                  f"--only {exp.experiment}` runs them.", ""]
        lines += _paper_lines(exp, [], preset_list=[], findings=findings)
        return lines
    if done < len(ids):
        of = f"`{preset}`" if len(set(shown.values())) == 1 else "the presets shown"
        lines += [f"Partial: {done} of {len(ids)} trials of {of} have results; the numbers below are over those.", ""]
    if "quick" in shown.values():
        rp = exp.preset("quick")
        idle = paper_idle_episodes()
        short = [p for p in exp.train.training_presets if p == "paper" and shown[p] == "quick" and rp.episodes_for(p) < idle]
        quick_of = [tp for tp, r in shown.items() if r == "quick"]
        lines += [("A first look (`quick`" if len(quick_of) == len(shown) else
                   f"For the {' and '.join(quick_of)} preset a first look (`quick`")
                  + "): one seed and few episodes, so the convergence episodes and the "
                  "claims below say little yet"
                  + (f"; the paper preset trains {rp.episodes_for('paper')} episodes, and its upper level first "
                     f"updates after {idle} or more (Algorithm 1's learning_starts), so its policies are still "
                     "the untrained ones" if short else "")
                  + ". The `full` preset has the paper's counts.", ""]
    if findings is not None and want not in plans:  # full where it can: a quick result is a first look
        findings.first_look |= {(exp.experiment, r.spec.training_preset) for r in results
                                if shown[r.spec.training_preset] == "quick"}
    rows = rows_of(exp, results)
    out = Path(root) / RESULTS_SUBDIR / exp.experiment
    figs: list[Path] = []
    kind = exp.kind
    if kind == "curves":
        figs = [fig_curves(exp, results, rows, out)]
        table = table_curves(exp, rows)
    elif kind == "trajectories":
        figs = fig_trajectories(exp, results, out)
        table = table_trajectories(exp, results, rows)
    elif kind == "loss_vs_growth":
        figs = [fig_xy(exp, rows, "lost_mb", "data lost per episode (Mb)", out, "lost_mb", "data growth per slot d_inc (Mb)")]
        table = table_settings(exp, rows, "lost_mb", "lost Mb", "lost_mb")
    elif kind == "collisions":
        figs = [fig_collisions(exp, rows, out)]
        table = table_settings(exp, rows, "collisions", "collisions", "collisions")
    elif kind == "nodes":
        figs = [fig_xy(exp, rows, "collected_mb", "data collected per episode (Mb)", out, "collected_mb",
                       "number of IoT nodes", bound=_node_bound(exp, plan))]
        table = table_settings(exp, rows, "collected_mb", "collected Mb", "collected_mb")
    elif kind == "hidden":
        figs = [fig_hidden(exp, rows, out)]
        table = table_hidden(exp, rows, results)
    elif kind == "ablation":
        figs = [fig_ablation(exp, rows, out)]
        table = table_ablation(exp, rows)
    else:
        figs = [fig_robustness(exp, rows, out)]
        table = table_robustness(exp, rows)
    for f in figs:
        if f is not None:
            lines += [f"![{exp.paper_item}]({f.relative_to(Path(root) / 'docs').as_posix()})", ""]
    lines += table + [""]
    lines += _paper_lines(exp, rows, preset_list=_presets(results, exp), findings=findings)
    if findings is not None:
        findings.rows[exp.experiment] = rows
    return lines


def _episodes_text(exp: Experiment, p: str) -> str:
    rp = exp.preset(p)
    if isinstance(rp.episodes, dict):
        return " / ".join(f"{rp.episodes[k]} ({k})" for k in exp.train.training_presets if k in rp.episodes)
    return str(rp.episodes)


def _paper_lines(exp: Experiment, rows: list[Row], preset_list: list[str],
                 findings: Findings | None = None) -> list[str]:
    lines = []
    if exp.paper.claims:
        lines += ["The paper's statements against ours (verdicts as stated at the top of this page):", ""]
        if preset_list:
            lines += ["| the paper says | " + " | ".join(preset_list) + " |", "|---|" + "---|" * len(preset_list)]
            labels = {v.tag: v.label or v.tag for v in exp.train.variants}
            for c in exp.paper.claims:
                cells = []
                for p in preset_list:
                    verdict, ev = check_claim(c, rows, p, labels, exp)
                    if findings is not None:
                        findings.add_verdict(exp.experiment, p, verdict)
                    cells.append(f"**{verdict}**" + (f" ({ev})" if ev else ""))
                lines.append(f"| {c.text} | " + " | ".join(cells) + " |")
        else:
            lines += [f"* {c.text}" for c in exp.paper.claims]
        lines.append("")
        for p in exp.train.training_presets if findings is not None else ():
            if p not in preset_list:  # no result of this preset yet: its claims have no data
                for _ in exp.paper.claims:
                    findings.add_verdict(exp.experiment, p, "no data")
    if exp.paper.notes:
        lines += [exp.paper.notes.strip(), ""]
    return lines


def compute_lines(plans: dict[str, Plan], root: Path) -> list[str]:
    from .compute import estimate, load_rates

    rates = load_rates()
    lines = ["## Compute", ""]
    if rates is None:
        return lines + ["No training rates measured yet (`hdrl reproduce --calibrate`).", ""]
    lines += [f"Estimated from the planned episodes and the rates measured by `hdrl reproduce --calibrate` "
              f"({rates['measured']}, {rates['cpu_count']} cores, one trial at a time; "
              "`hdrl_planner/reproduce/rates.yaml`): training plus evaluation, CPU hours (one core each). A trial "
              "shared by several experiments is charged to the first (\"new\"), and the greedy and oracle "
              "evaluation once per equal setting, as a sweep runs it (the trials on equal settings share it). "
              "Upper bounds for the paper preset, "
              f"whose first {paper_idle_episodes()} or more episodes do not update the upper level (rates assume "
              "every episode updates both levels). Left: the full preset's trials not done yet for the experiment "
              "and their CPU hours (the training of a trial no experiment has done yet is charged to the first).", "",
              "| experiment | " + " | ".join(f"{p}: trials (new) | {p}: episodes | {p}: CPU h" for p in plans)
              + " | full: left (CPU h) |",
              "|---|" + "---|---|---|" * len(plans) + "---|"]
    ests = {p: estimate(pl, rates) for p, pl in plans.items()}
    left = estimate(plans["full"], rates, root)
    names = list(next(iter(plans.values())).by_experiment)
    for name in names:
        cells = []
        for p in plans:
            e = ests[p]["experiments"][name]
            cells.append(f"{e['planned']} ({e['new']}) | {e['episodes']:,} | {_fmt(e['cpu_hours'])}")
        e = left["experiments"][name]
        cells.append(f"{e['left']} ({_fmt(e['left_cpu_hours'])})")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    cells = []
    for p in plans:
        tot = ests[p]["total"]
        cells.append(f"{tot['trials']} | {tot['episodes']:,} | {_fmt(tot['cpu_hours'])}")
    tot = left["total"]
    cells.append(f"{tot['left']} ({_fmt(tot['left_cpu_hours'])})")
    lines.append("| **all** | " + " | ".join(cells) + " |")
    cores = os.cpu_count() or 1
    lines += ["", "On this machine (" + f"{cores} cores, {cores} trials at a time): "
              + ", ".join(f"`{p}` about {_fmt(ests[p]['total']['cpu_hours'] / cores)} h" for p in plans
                          if ests[p]['total']['cpu_hours'] is not None) + " of wall-clock time"
              + (f"; what is left of `full`, about {_fmt(tot['left_cpu_hours'] / cores)} h."
                 if tot["left_cpu_hours"] is not None else ".")]
    if any(ests[p]["incomplete_rates"] for p in plans):
        lines.append("Some trial classes have no measured rate and are left out of the hours.")
    return lines + [""] + rate_check_lines(plans["full"], root, rates)


def rate_check_lines(plan: Plan, root: Path, rates: dict) -> list[str]:
    """The calibrated rate of each class beside the one its done `full` trials took themselves."""
    from .compute import observed_rates

    seen = observed_rates(plan, root)
    if not seen:
        return []
    lines = ["The calibration against the trials themselves: seconds per training episode of each class, "
             "calibrated and as the done `full` trials took it (their own training time over their episodes, "
             "median over the trials; two trials at a time, with whatever else ran beside them, so the "
             "machine's day-to-day speed shows in the spread).", "",
             "| training preset | algorithm | hidden | calibrated | trials done | median | range | median / calibrated |",
             "|---|---|---|---|---|---|---|---|"]
    for key in sorted(seen, key=lambda k: (k[0] != "paper", k[1], k[2])):
        vals = seen[key]
        cal = rates["by_key"].get(key, {}).get("train_s_per_episode")
        med = float(np.median(vals))
        lines.append(f"| {key[0]} | {ALGO_NAMES.get(key[1], key[1])} | {key[2]} | {_fmt(cal, 2)} | {len(vals)} | "
                     f"{med:.2f} | {min(vals):.2f}-{max(vals):.2f} | {_fmt(med / cal if cal else None, 2)} |")
    return lines + [""]


def build(root: Path, experiments: list[Experiment], want: str = "auto") -> tuple[str, list[Path]]:
    plans = {p: make_plan(experiments, p) for p in ("quick", "full")}
    lines = ["# Section 4 of the paper, reproduced", "",
             "Generated by `hdrl reproduce` (`make reproduce`) from the results committed under "
             f"`docs/results/reproduce/` and the experiment files {_experiments_text(experiments)} "
             "(the paper's values come from those files); do not edit by hand. `hdrl reproduce --run --preset quick` "
             "(a first look) or `--preset full` (the paper's counts) runs the missing trials on Ray Tune "
             "(with `--commit`, each finished trial is committed to git as it finishes).", "",
             "References beside every reward: **greedy** and **oracle** (README, References), evaluated by each trial "
             "on its own settings and evaluation seeds (under its training preset's config: the oracle's reach "
             "candidate reads the collection potential's `agent.potential_horizons_slots` and "
             "`agent.potential_normalised`, which the default preset changes, so on a layout where that candidate "
             "wins the two presets' oracles differ), and the **ceiling**, the attainable-reward bound of "
             "`hdrl_planner.bounds`. Training presets: `paper` keeps Table 4 and Algorithm 1; `default` is ours "
             f"(README, Learning: presets). Convergence: the first episode after which the {WINDOW}-episode moving "
             f"average of the training reward stays within {TOLERANCE:.0%} of the reward ceiling of its training scenario (of "
             "its final value where that is larger in magnitude) around its final value: one band for every algorithm "
             "of a scenario, whatever reward it ends at (`hdrl_planner.reproduce.convergence`; over the learner's own "
             "episodes: the default preset's expert-flown first episodes are counted but not judged). A run whose "
             f"average has not stayed in that band for its last {WINDOW} episodes (half the run "
             "where that is shorter) has **not converged**: the tables say so, and a comparison counts it at its last "
             "episode, a lower bound. The paper's statements are checked against ours: **holds**, **does not hold**, or **within "
             f"the noise** where the difference is less than {NOISE_Z:g} standard errors (about 95 %), from the "
             "spread over the seeds where two or more are done, else over the one trial's episodes (its last "
             f"{WINDOW} training episodes, or its evaluation episodes). Values with no such estimate (a convergence "
             "episode of one seed, a landed rate) and checks against a fixed value are compared as they are.", "",
             "## Status", "", "| experiment | paper item | quick | full |", "|---|---|---|---|"]
    for exp in experiments:
        cells = []
        for p, pl in plans.items():
            d, k, n = done_counts(root, pl, exp.experiment)
            cells.append((f"{d} of {n}" if d or k else f"not run yet (0 of {n} trials)") + (f" (+{k} stale)" if k else ""))
        lines.append(f"| [{exp.experiment}](#{_anchor(exp)}) | {exp.paper_item} | {' | '.join(cells)} |")
    lines.append("")
    findings = Findings()
    sections = [line for exp in experiments for line in experiment_section(root, exp, plans, want, findings)]
    lines += summary_lines(experiments, findings, {e.experiment: _anchor(e) for e in experiments}, ALGO_NAMES)
    lines += compute_lines(plans, root)
    lines += sections
    figures = sorted((Path(root) / RESULTS_SUBDIR).glob("*/*.png"))
    return "\n".join(lines).rstrip() + "\n", figures


def _experiments_text(experiments: list[Experiment]) -> str:
    """Where the experiment files are: the packaged ones by their path in the repository, else the folder."""
    from .spec import EXPERIMENTS_DIR

    dirs = {Path(e.source).parent.resolve() for e in experiments if e.source}
    if not dirs or dirs == {EXPERIMENTS_DIR.resolve()}:
        return "`src/hdrl_planner/hdrl_planner/reproduce/experiments/*.yaml`"
    return ", ".join(f"`{d}/*.yaml`" for d in sorted(dirs))


def _anchor(exp: Experiment) -> str:
    text = f"{exp.paper_item}: {exp.title}".lower()
    return "".join(c for c in text.replace(" ", "-") if c.isalnum() or c in "-_")


def write_report(root: Path, experiments: list[Experiment], want: str = "auto",
                 out: Path | None = None) -> tuple[Path, list[Path]]:
    root = Path(root)
    for old in (root / RESULTS_SUBDIR).glob("*/*.png"):  # figures are regenerated (or dropped) every time
        if old.stem.split("-")[0] in {e.experiment for e in experiments}:
            old.unlink()
    text, figures = build(root, experiments, want)
    out = out or root / "docs" / "REPRODUCTION.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return out, figures
