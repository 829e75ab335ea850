"""Noise-free evaluation of trained actors (or any policy) over K episodes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..bounds import reward_ceiling, with_ceiling
from ..layouts import TIE_TOLERANCE
from hdrl_interfaces.config import Config
from ..runner import run_episode
from .actors_file import learned_node_counts
from .learned import LearnedPolicy

EVAL_SEED_BASE = 1_000_000  # evaluation episodes never reuse training seeds (seed * 100_003 + e)


def summarise(summaries: list[dict]) -> dict:
    def stats(key):
        v = np.array([float(s[key]) for s in summaries])
        return {"mean": float(v.mean()), "std": float(v.std()), "median": float(np.median(v)),
                "min": float(v.min()), "max": float(v.max())}

    out = {
        "episodes": len(summaries),
        "reward": stats("reward"), "collected_mb": stats("collected_mb"), "lost_mb": stats("lost_mb"),
        "collisions": stats("collisions"), "flight_periods": stats("flight_periods"),
        "landed_rate": float(np.mean([s["landed"] for s in summaries])),
        "crashed_rate": float(np.mean([s["crashed"] for s in summaries])),
    }
    if all("ceiling" in s for s in summaries):
        out["ceiling"] = float(np.mean([s["ceiling"] for s in summaries]))
        out["reward_fraction_of_ceiling"] = out["reward"]["mean"] / out["ceiling"] if out["ceiling"] > 0 else None
        out["per_episode_reward"] = [float(s["reward"]) for s in summaries]
    return out


def evaluate_policy(policy, scenario, config: Config, episodes: int, seed: int = 0, backend: str = "direct",
                    on_episode=None) -> dict:
    """``episodes`` noise-free episodes of ``policy`` on the evaluation seeds of ``seed``, summarised;
    ``on_episode(k, summary)``, if given, after each (progress).  ``scenario`` may be a list of
    layouts (a folder's, ``reproduce`` trials): the same episodes on each, summarised together."""
    from ..envs import make_sim

    layouts = list(scenario) if isinstance(scenario, (list, tuple)) else [scenario]
    summaries, names = [], []
    for layout in layouts:
        sim = make_sim(layout, config, backend)
        try:
            for k in range(episodes):
                s = run_episode(sim, policy, EVAL_SEED_BASE + seed * 10_007 + k)
                summaries.append(with_ceiling(s, reward_ceiling(sim.scenario, config, sim.start_cell).reward))
                if on_episode is not None:
                    on_episode(len(summaries) - 1, summaries[-1])
        finally:
            close = getattr(sim, "close", None)
            if close:
                close()
        names.append(sim.scenario.name)
    out = summarise(summaries)
    out["scenario"] = ", ".join(names)
    return out


def evaluate(model: Path, scenario, config: Config, episodes: int, seed: int = 0, backend: str = "direct") -> dict:
    policy = LearnedPolicy.load(model, config.agent)
    from hdrl_interfaces.scenario import Scenario, load_scenario

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, config)
    policy.check_scenario(sc, config)  # before the sim (and its LoS table) is built
    out = evaluate_policy(policy, sc, config, episodes, seed, backend)
    out.update(model=str(model), algo=policy.algo, bandwidth_hz=config.channel.bandwidth_hz,
               delta_csi_db=config.channel.delta_csi_db, delta_inf=config.channel.delta_inf,
               num_nodes=sc.num_nodes, learned_node_counts=list(learned_node_counts(policy.meta)))
    note = policy.node_count_note(sc.num_nodes)
    out["notes"] = [note] if note else []
    return out


#: The reference planners ``hdrl eval`` flies beside the evaluated one (README, References).
DEFAULT_REFERENCES = ("greedy", "oracle")


def reference_results(scenario, config: Config, names, episodes: int, seed: int = 0) -> dict[str, dict]:
    """Per reference policy in ``names``, its summary on the evaluation episodes of ``seed`` (the
    in-process backend: the ROS one is the same bit for bit)."""
    from ..policies import load_policy

    return {name: evaluate_policy(load_policy(name, "", config), scenario, config, episodes, seed) for name in names}


def compared(result: dict, refs: dict[str, dict]) -> dict:
    """``result`` (of :func:`evaluate` or :func:`evaluate_policy`) with ``references``: each of
    ``refs`` (:func:`reference_results` of the same episodes), with the evaluated planner's mean
    reward minus the reference's (``difference_mean``) and the episodes where the planner's reward
    is at least the reference's (``at_least_episodes``)."""
    mine = result["per_episode_reward"]
    out = {}
    for name, r in refs.items():
        out[name] = {**r, "difference_mean": result["reward"]["mean"] - r["reward"]["mean"],
                     "at_least_episodes": int(sum(m >= g - TIE_TOLERANCE for m, g in zip(mine, r["per_episode_reward"])))}
    return {**result, "references": out}


def with_references(result: dict, scenario, config: Config, names, episodes: int, seed: int = 0) -> dict:
    """``result`` beside the reference policies ``names`` on the same episodes (:func:`compared`)."""
    return compared(result, reference_results(scenario, config, names, episodes, seed))


def over_layouts(results: list[dict]) -> dict:
    """What a folder of layouts adds up to (``hdrl eval --scenario FOLDER``): the mean over the
    layouts of each one's mean reward, and per reference its mean and the layouts where the
    planner's mean reward is at least the reference's (``at_least_layouts``)."""
    out = {"layouts": len(results), "reward_mean": float(np.mean([r["reward"]["mean"] for r in results]))}
    refs = {}
    for name in results[0].get("references", {}):
        means = [(r["reward"]["mean"], r["references"][name]["reward"]["mean"]) for r in results]
        refs[name] = {"reward_mean": float(np.mean([g for _, g in means])),
                      "at_least_layouts": int(sum(m >= g - TIE_TOLERANCE for m, g in means))}
    out["references"] = refs
    return out


def format_eval_layouts(folder: str, results: list[dict], summary: dict) -> str:
    """The table of ``hdrl eval --scenario FOLDER``: a row per layout, the mean, the counts, the notes."""
    first = results[0]

    def nodes_of(model: str) -> str:  # the layouts' node counts a model flew (the default planner: two models)
        counts = sorted({r["num_nodes"] for r in results if r.get("model") == model})
        return f"the layouts of {', '.join(map(str, counts))} node{'s' * (counts != [1])}"

    names = list(first.get("references", {}))
    lines = [f"evaluation: {first.get('algo', 'policy')} over {len(results)} layouts in {folder}, "
             f"{first['episodes']} episodes each, noise-free"]
    models = list(dict.fromkeys(r["model"] for r in results if "model" in r))
    lines += [f"  model          {m}" + (f" ({nodes_of(m)})" if len(models) > 1 else "") for m in models]
    width = max(len("layout"), *(len(r["file"]) for r in results))
    head = f"  {'layout':<{width}}  nodes  {'reward':>9}" + "".join(f"  {n:>9}" for n in names)
    lines.append(head)
    for r in results:
        lines.append(f"  {r['file']:<{width}}  {r['num_nodes']:>5}  {r['reward']['mean']:>9.2f}"
                     + "".join(f"  {r['references'][n]['reward']['mean']:>9.2f}" for n in names))
    lines.append(f"  {'mean':<{width}}  {'':>5}  {summary['reward_mean']:>9.2f}"
                 + "".join(f"  {summary['references'][n]['reward_mean']:>9.2f}" for n in names))
    planner = ("the model" if len(models) == 1 else "the planner") if models else first.get("algo", "the policy")
    if names:
        counts = ", ".join(f"{n}'s on {summary['references'][n]['at_least_layouts']} of {len(results)}" for n in names)
        lines.append(f"  {planner}'s mean reward is at least {counts} layouts")
    notes = {}
    for r in results:
        for note in r.get("notes", []):
            notes.setdefault(note, []).append(r["file"])
    lines += [f"  note ({', '.join(files)}): {note}" for note, files in notes.items()]
    return "\n".join(lines)


def format_eval(r: dict) -> str:
    def ms(key, unit=""):
        s = r[key]
        return f"{s['mean']:.2f} +- {s['std']:.2f}{unit} (min {s['min']:.2f}, max {s['max']:.2f})"

    lines = [f"evaluation: {r.get('algo', 'policy')} on {r['scenario']}, {r['episodes']} episodes, noise-free"]
    if "model" in r:
        lines.append(f"  model          {r['model']}")
        lines.append(f"  channel        B = {r['bandwidth_hz']:.0f} Hz, Delta_CSI = {r['delta_csi_db']} dB, "
                     f"Delta_INF = {r['delta_inf']}")
    lines += [f"  reward         {ms('reward')}", f"  collected      {ms('collected_mb', ' Mb')}",
              f"  lost           {ms('lost_mb', ' Mb')}", f"  collisions     {ms('collisions')}",
              f"  landed         {100 * r['landed_rate']:.0f}% of episodes, crashed {100 * r['crashed_rate']:.0f}%"]
    if r.get("ceiling"):
        lines.append(f"  ceiling        {r['ceiling']:.2f} (mean reward = {100 * r['reward_fraction_of_ceiling']:.1f}% of it)")
    planner = "the model" if "model" in r else r.get("algo", "the policy")
    for name, ref in r.get("references", {}).items():
        lines.append(f"  {name:<14} {ref['reward']['mean']:.2f} +- {ref['reward']['std']:.2f} on the same episodes: "
                     f"{planner} {ref['difference_mean']:+.2f}, at least {name}'s reward in "
                     f"{ref['at_least_episodes']} of {ref['episodes']}")
    lines += [f"  note           {note}" for note in r.get("notes", [])]
    return "\n".join(lines)


def format_comparison(where: str, labels: list[str], paths: dict[str, str], rows: list[dict], summary: dict) -> str:
    """The table of ``hdrl eval MODEL MODEL ...``: a row per layout with each model's mean reward and
    the references', the means, and per model the layouts where it is at least each reference and
    where it is the best of the models."""
    first = rows[0]["results"][labels[0]]
    names = list(first.get("references", {}))
    lines = [f"comparison: {len(labels)} models {where}, {first['episodes']} episodes each, noise-free, the same "
             "episodes for every planner"]
    width = max(len("layout"), *(len(r.get("file") or r["scenario"]) for r in rows))
    col = max(9, *(len(label) for label in labels))
    lines += [f"  {label:<{col}}  {paths[label]}" for label in labels]
    lines.append(f"  {'layout':<{width}}  nodes" + "".join(f"  {c:>{col}}" for c in labels + names) + "    ceiling")
    for r in rows:
        res = r["results"]
        cells = [res[label]["reward"]["mean"] for label in labels] + \
                [res[labels[0]]["references"][n]["reward"]["mean"] for n in names]
        ceiling = res[labels[0]].get("ceiling")
        lines.append(f"  {r.get('file') or r['scenario']:<{width}}  {r['num_nodes']:>5}"
                     + "".join(f"  {c:>{col}.2f}" for c in cells) + (f"  {ceiling:>9.2f}" if ceiling else ""))
    if len(rows) > 1:
        means = [summary[label]["reward_mean"] for label in labels] + \
                [summary[labels[0]]["references"][n]["reward_mean"] for n in names]
        lines.append(f"  {'mean':<{width}}  {'':>5}" + "".join(f"  {c:>{col}.2f}" for c in means))
    for n in names:
        if len(rows) > 1:
            counts = ", ".join(f"{label} on {summary[label]['references'][n]['at_least_layouts']}" for label in labels)
            lines.append(f"  mean reward at least {n}'s, of {len(rows)} layouts: {counts}")
        else:
            counts = ", ".join(f"{label} in {rows[0]['results'][label]['references'][n]['at_least_episodes']}"
                               for label in labels)
            lines.append(f"  reward at least {n}'s, of {first['episodes']} episodes: {counts}")
    if len(rows) > 1:
        best = {label: 0 for label in labels}
        for r in rows:
            top = max(r["results"][label]["reward"]["mean"] for label in labels)
            for label in labels:
                best[label] += r["results"][label]["reward"]["mean"] >= top - TIE_TOLERANCE
        lines.append(f"  the best (or tied) model, of {len(rows)} layouts: "
                     + ", ".join(f"{label} on {best[label]}" for label in labels))
    notes = {}
    for r in rows:
        for label in labels:
            for note in r["results"][label].get("notes", []):
                notes.setdefault((label, note), []).append(r.get("file") or r["scenario"])
    lines += [f"  note ({label}; {', '.join(files)}): {note}" for (label, note), files in notes.items()]
    return "\n".join(lines)
