"""The summary at the top of docs/REPRODUCTION.md: the paper's statements counted by verdict, per
experiment and training preset, and where our numbers differ from the paper's, with the reasons.

Every number in it comes from the committed results (the rows the experiment sections built) or
from the training presets' configuration; nothing is typed in.  The reasons are the measured ones of
the README (Learning: presets, References) and MODEL.md, cited there.  A reason whose evidence is not
in the results yet (no Fig. 6 trial of that preset) is left out, and a reason the results do not
bear out (no algorithm below the paper's reward, say) is not stated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .convergence import TOLERANCE, WINDOW, settled_episodes
from .fmt import fmt, pct
from .plan import preset_config, scenario_name

if TYPE_CHECKING:  # the report's types, for the signatures only (the report imports this module)
    from .report import Row
    from .spec import Experiment

#: The verdicts of :func:`hdrl_planner.reproduce.report.check_claim`, in the order they are counted.
VERDICT_ORDER = ("holds", "does not hold", "within the noise", "no data")
#: How the summary marks the verdicts judged on ``quick`` results (:attr:`Findings.first_look`).
FIRST_LOOK = "(a first look: `quick`)"
#: Within this share of a reference "reaches" it (an algorithm the oracle, the oracle the ceiling).
NEAR_ORACLE = 0.01


@dataclass
class Findings:
    """What the experiment sections found, collected while they are written.

    ``verdicts``: (experiment, training preset) -> the verdict of each of its claims;
    ``rows``: experiment -> its rows (the numbers of its tables);
    ``first_look``: the (experiment, training preset) pairs judged on ``quick`` results because that
    training preset has no ``full`` result yet, in a report that shows ``full`` where it can: one seed
    and few episodes, counted apart from the rest."""

    verdicts: dict[tuple[str, str], list[str]] = field(default_factory=dict)
    rows: dict[str, list[Row]] = field(default_factory=dict)
    first_look: set[tuple[str, str]] = field(default_factory=set)

    def add_verdict(self, experiment: str, training_preset: str, verdict: str) -> None:
        self.verdicts.setdefault((experiment, training_preset), []).append(verdict)


def verdict_counts(verdicts: list[str]) -> str:
    """``["holds", "holds", "no data"]`` -> ``"2 hold, 1 no data"`` (in :data:`VERDICT_ORDER`)."""
    words = {"holds": ("holds", "hold"), "does not hold": ("does not hold", "do not hold"),
             "within the noise": ("within the noise", "within the noise"), "no data": ("no data", "no data")}
    parts = []
    for v in VERDICT_ORDER:
        n = verdicts.count(v)
        if n:
            parts.append(f"{n} {words[v][0] if n == 1 else words[v][1]}")
    return ", ".join(parts) if parts else "-"


def paper_idle_episodes() -> int:
    """Episodes before the paper preset's upper level first updates: its learning_starts transitions at
    one per flight period, and at most the episode-length bound of periods per episode."""
    cfg = preset_config("paper")
    from hdrl_interfaces.config import episode_bound

    periods, _slots = episode_bound(cfg)
    return math.ceil(cfg.agent.upper.learning_starts / periods)


def _join(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def verdict_table(experiments: list[Experiment], findings: Findings, anchors: dict[str, str]) -> list[str]:
    presets = list(dict.fromkeys(p for e in experiments for p in e.train.training_presets))
    lines = ["The paper's statements (the last table of each section below), counted by verdict:", "",
             "| experiment | paper item | " + " | ".join(f"{p} preset" for p in presets) + " |",
             "|---|---|" + "---|" * len(presets)]
    totals: dict[str, list[str]] = {p: [] for p in presets}
    first_look: dict[str, int] = {p: 0 for p in presets}  # verdicts judged on a first look, per column
    for exp in experiments:
        if not exp.paper.claims:
            continue
        cells = []
        for p in presets:
            got = findings.verdicts.get((exp.experiment, p), [])
            if (exp.experiment, p) in findings.first_look:
                first_look[p] += len(got)
                cells.append(f"{verdict_counts(got)} {FIRST_LOOK}")
            else:
                totals[p] += got
                cells.append(verdict_counts(got))
        lines.append(f"| [{exp.experiment}](#{anchors[exp.experiment]}) | {exp.paper_item} | " + " | ".join(cells) + " |")

    def total(p: str) -> str:
        text = verdict_counts(totals[p])
        if first_look[p]:
            text = ("" if text == "-" else text + "; ") + f"{first_look[p]} more on a first look (`quick`)"
        return f"**{text}**"

    lines.append("| **all** | | " + " | ".join(total(p) for p in presets) + " |")
    if any(first_look.values()):
        lines += ["", f"A cell marked {FIRST_LOOK}: that training preset has no `full` result of the experiment "
                  "yet, so its statements are judged on the `quick` trials (one seed, few episodes), which say "
                  "little; the totals count them apart."]
    return lines + [""]


def _curves_experiment(experiments: list[Experiment]) -> Experiment | None:
    """The training-curve experiment (Fig. 6), whose runs the reasons below read."""
    return next((e for e in experiments if e.kind == "curves"), None)


def _curve_rows(experiments: list[Experiment], findings: Findings, preset: str):
    """The training-curve experiment (Fig. 6) and its first-setting rows of ``preset``, by algorithm."""
    exp = _curves_experiment(experiments)
    if exp is None:
        return None, {}
    rows = {r.algo: r for r in findings.rows.get(exp.experiment, [])
            if r.training_preset == preset and r.setting == 0}
    return exp, {a: rows[a] for a in exp.train.algorithms if a in rows}


def _paper_reward(exp: Experiment, algo: str) -> float | None:
    """The paper's numeric reward for ``algo`` in ``exp`` (its Table 4 size where a table lists several)."""
    vals = [v for v in exp.paper.values if v.algorithm == algo and v.reward is not None]
    return vals[0].reward if vals else None


def paper_preset_reason(experiments: list[Experiment], findings: Findings, names: dict[str, str]) -> list[str]:
    exp, rows = _curve_rows(experiments, findings, "paper")
    short = {a: r for a, r in rows.items() if _paper_reward(exp, a) is not None
             and r.metric("eval_reward") is not None and r.metric("eval_reward") < _paper_reward(exp, a)}
    if not short:
        return []
    cfg = preset_config("paper")
    up, lo, rw = cfg.agent.upper, cfg.agent.lower, cfg.reward
    evals = _join([f"{names[a]} {fmt(r.metric('eval_reward'))} ({pct(r.metric('landed_rate'))} landed)"
                   for a, r in rows.items()])
    papers = _join([f"{fmt(_paper_reward(exp, a), 2)} for {names[a]}" for a in short])
    oracle = next(iter(rows.values())).reference("oracle")
    spreads = [r.metric_std("final_reward") for r in rows.values() if r.metric_std("final_reward") is not None]
    seeds = max(len(r.results) for r in rows.values())
    text = (f"* **The paper preset (Table 4 and Algorithm 1 as written) falls short of the paper's rewards.** "
            f"Noise-free evaluation of the {exp.paper_item} models, mean over the seeds: {evals}; the paper "
            f"reports {papers}, and the oracle reaches {fmt(oracle)}. A UAV that does not land flies until the "
            f"battery is empty: it pays the return penalty r_return while E <= E_tsd and the crash penalty "
            f"r_nland = {rw.crash_factor_distance:g} d_re {'-' if rw.crash_factor_constant < 0 else '+'} "
            f"{abs(rw.crash_factor_constant):g} at the end (MODEL.md 7).")
    if spreads and seeds > 1:
        text += (f" The seeds spread widely (final MA100 std up to {fmt(max(spreads))} over {seeds} seeds), which puts "
                 "many of the paper's comparisons on this preset within the noise.")
    runs = [res for r in rows.values() for res in r.results]
    moving = [res for res in runs if res.converged_episode is None]
    if moving:
        episodes = sorted({len(res.rewards) for res in moving if res.rewards is not None})
        text += (f" {len(moving)} of its {len(runs)} {exp.paper_item} runs have not converged by their last episode"
                 + (f" ({_join([str(e) for e in episodes])})" if episodes else "")
                 + f": their {WINDOW}-episode average was still outside the band ({TOLERANCE:.0%} of the ceiling) around "
                 "its final value within "
                 f"their last {_join([str(settled_episodes(e)) for e in episodes]) or WINDOW} episodes (the "
                 "convergence rule, top of this page).")
    ours = preset_config("default").agent
    settings = []  # (the paper preset's setting in words, whether the default preset changes it)
    settings.append((f"the upper level does not update before its buffer holds {up.learning_starts} transitions "
                     f"({paper_idle_episodes()} or more episodes)", ours.upper.learning_starts != up.learning_starts))
    settings.append((f"the option scores explore with N(0, {up.exploration_noise:g}^2) noise and the band scores with "
                     f"N(0, {lo.exploration_noise:g}^2)", (ours.upper.exploration_noise, ours.lower.exploration_noise)
                     != (up.exploration_noise, lo.exploration_noise)))
    if cfg.agent.upper_critic_input == "scores":
        settings.append(("the upper critic reads the raw option scores, whose common level the actor loss can drive "
                         "without bound (README, \"Softmax upper critic\")", ours.upper_critic_input != "scores"))
    settings.append((f"the lower target network moves with tau = {lo.tau:g}", ours.lower.tau != lo.tau))
    changed = [words for words, differs in settings if differs]
    if changed:
        text += (" The default preset changes these settings of Table 4 and Algorithm 1, among others, each change "
                 "measured and each a config key (README, Learning: presets): " + "; ".join(changed) + ".")
    text += (" The paper gives neither its spread over seeds nor how often its UAV landed, so whether its numbers "
             "are typical seeds cannot be told.")
    return [text]


def default_convergence_reason(experiments: list[Experiment], findings: Findings, names: dict[str, str]) -> list[str]:
    exp, rows = _curve_rows(experiments, findings, "default")
    cfg = preset_config("default")
    first = cfg.agent.expert_episodes + 1  # the first episode the learner flies (counted from 1)
    at_first = [a for a, r in rows.items() if r.results and all(res.converged_episode == first for res in r.results)]
    if len(at_first) < 2 or not cfg.agent.expert_episodes:
        return []
    return [f"* **The default preset converges at episode {first}: {_join([names[a] for a in at_first])}, every seed.** "
            f"Its first {cfg.agent.expert_episodes} episodes are flown by the experts, and the actor loss adds "
            f"{cfg.agent.upper.expert_weight:g} x the cross-entropy toward the experts' actions to -Q (README, Learning: "
            "presets), so the convergence rule finds the first episode the learner flies itself. The paper's "
            "\"converges faster\" statements then compare equal episodes and do not hold on this preset: that measures "
            "the imitation, not the hierarchy, whose speed the paper preset can show."]


def default_band_reason(experiments: list[Experiment], findings: Findings, names: dict[str, str]) -> list[str]:
    exp, rows = _curve_rows(experiments, findings, "default")
    if not rows:
        return []
    any_row = next(iter(rows.values()))
    oracle, ceiling, greedy = any_row.reference("oracle"), any_row.ceiling(), any_row.reference("greedy")
    if oracle is None or ceiling is None or oracle < (1 - NEAR_ORACLE) * ceiling:
        return []  # the oracle short of the ceiling: something else than energy and timing binds
    reward = {a: r.metric("eval_reward") for a, r in rows.items() if r.metric("eval_reward") is not None}
    reach = [a for a, v in reward.items() if v >= (1 - NEAR_ORACLE) * oracle]
    text = (f"* **Under the default configuration the band does not bind on scenario {scenario_name(any_row.scenario)}: "
            f"energy and timing decide the reward.** The oracle reaches {fmt(oracle)} against the ceiling {fmt(ceiling)} (the reward of collecting "
            "everything that grows while flying the shortest way to the landing zone, hovering there and landing; "
            f"`hdrl_planner.bounds`) and greedy {fmt(greedy)}")
    if reach:
        text += (f"; with the default preset {_join([f'{names[a]} {fmt(reward[a])}' for a in reach])} "
                 f"{'comes' if len(reach) == 1 else 'come'} within {NEAR_ORACLE:.0%} of the oracle")
    cfg = preset_config("default")
    growth = cfg.field.growth_mb
    lost = _lost_at(experiments, findings, "default", growth)
    below = [a for a in reward if a not in reach and a in lost]
    if below:
        text += (f", while {_join([f'{names[a]} ({fmt(reward[a])}) loses {fmt(lost[a])} Mb' for a in below])} "
                 f"per episode to the storage cap at the trained growth d_inc = {growth:g} Mb (Fig. 8), and r_lo "
                 f"counts {cfg.reward.loss_penalty:g} for every node at the cap in every slot (MODEL.md 7)")
    text += (". So the algorithms that split the band well differ little here; the band binds where the paper's "
             "later experiments push it: more data growth per slot (Fig. 8), more nodes (Fig. 11) and the reduced "
             "band of Fig. 12.")
    return [text]


def _lost_at(experiments: list[Experiment], findings: Findings, preset: str, growth: float) -> dict[str, float]:
    """Per algorithm, the data lost per episode (Mb) at data growth ``growth`` (the loss experiment's rows)."""
    exp = next((e for e in experiments if e.kind == "loss_vs_growth"), None)
    if exp is None:
        return {}
    out = {}
    for r in findings.rows.get(exp.experiment, []):
        if r.training_preset == preset and r.x is not None and math.isclose(r.x, growth) and r.metric("lost_mb") is not None:
            out[r.algo] = r.metric("lost_mb")
    return out


def model_reason(experiments: list[Experiment], findings: Findings) -> list[str]:
    from ..learning.cost import PAPER_DIMS

    rows = _curve_rows(experiments, findings, "default")[1] or _curve_rows(experiments, findings, "paper")[1]
    if not rows:
        return []
    any_row = next(iter(rows.values()))
    ceiling = any_row.ceiling()
    best = max((v.reward for e in experiments for v in e.paper.values if v.reward is not None), default=None)
    text = ("* **Our simulator is the paper's model with MODEL.md's resolutions, so our rewards are on the paper's scale "
            "but not its numbers.** The paper's maps are figures only, so the three layouts are MODEL.md's, as are the "
            "points its text leaves open (README, Model choices)")
    if ceiling is not None and best is not None:
        text += (f"; the attainable reward on scenario {scenario_name(any_row.scenario)} is {fmt(ceiling)} (the ceiling), "
                 "against the paper's "
                 f"best reported reward, {fmt(best, 2)}")
    # the input sizes of the map features (the paper preset's inputs; the default preset has its own)
    paper_rows = _curve_rows(experiments, findings, "paper")[1]
    dims = next(iter(paper_rows.values())).results[0].eval.get("dims") or {} if paper_rows else {}
    if dims.get("upper_in"):
        text += (f". Our frozen encoder turns the map layers into {dims['upper_in']} / {dims.get('lower_in', '-')} "
                 f"actor inputs (the paper preset's), where the paper's has {PAPER_DIMS['upper']} / {PAPER_DIMS['lower']} "
                 "(README, Model choices), so Table 5's cost columns are computed at the paper's sizes, where they "
                 "match it")
    return [text + "."]


def summary_lines(experiments: list[Experiment], findings: Findings, anchors: dict[str, str],
                  names: dict[str, str]) -> list[str]:
    """The summary section: the verdict counts, then where and why ours differs from the paper."""
    lines = ["## Summary: where we agree with the paper, and where we differ", ""]
    lines += verdict_table(experiments, findings, anchors)
    reasons = (paper_preset_reason(experiments, findings, names)
               + default_convergence_reason(experiments, findings, names)
               + default_band_reason(experiments, findings, names)
               + model_reason(experiments, findings))
    if reasons:
        curves = _curves_experiment(experiments)
        quick = [p for p in ("paper", "default") if curves and (curves.experiment, p) in findings.first_look]
        lines += ["Where our numbers differ from the paper's, and why"
                  + (f" (the {' and '.join(quick)} preset's numbers from a first look, `quick`)" if quick else "")
                  + ":", ""] + reasons + [""]
    return lines
