"""The paper's Fig. 7 row from recorded data: map with trajectory, cumulative data per node per
slot, and bandwidth ratio per node averaged over every 12 slots."""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from hdrl_interfaces.world import GridMap  # noqa: E402

ZONE_COLOURS = {".": "#ffffff", "C": "#8fd18f", "F": "#f08c8c", "B": "#9a9a9a", "T": "#8cb8f0", "L": "#f5d67a"}
ZONE_NAMES = {"C": "comm. obstacle", "F": "no-fly", "B": "both", "T": "take-off", "L": "landing"}


def draw_map(ax, world: GridMap, node_cells, jammer_cells, cells: np.ndarray | None = None) -> None:
    codes = list(ZONE_COLOURS)
    index = np.vectorize(codes.index)(world.codes)
    ax.imshow(index, origin="lower", cmap=ListedColormap([ZONE_COLOURS[c] for c in codes]), vmin=0,
              vmax=len(codes) - 1, extent=(0, world.size, 0, world.size))
    ax.set_xticks(range(0, world.size + 1, 2))
    ax.set_yticks(range(0, world.size + 1, 2))
    ax.grid(color="#dddddd", linewidth=0.4)
    for i, (x, y) in enumerate(node_cells):
        ax.plot(x + 0.5, y + 0.5, "o", color="tab:blue", ms=7)
        ax.annotate(str(i + 1), (x + 0.5, y + 0.5), xytext=(4, 4), textcoords="offset points", fontsize=8)
    for x, y in jammer_cells:
        ax.plot(x + 0.5, y + 0.5, "x", color="tab:red", ms=9, mew=2)
    if cells is not None and len(cells):
        ax.plot(cells[:, 0] + 0.5, cells[:, 1] + 0.5, "-", color="k", lw=1.5)
        ax.plot(cells[0, 0] + 0.5, cells[0, 1] + 0.5, "s", color="tab:green", ms=8, label="start")
        ax.plot(cells[-1, 0] + 0.5, cells[-1, 1] + 0.5, "*", color="tab:purple", ms=12, label="end")
    handles = [plt.Rectangle((0, 0), 1, 1, color=ZONE_COLOURS[c]) for c in ZONE_NAMES]
    ax.legend(handles, list(ZONE_NAMES.values()), loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3,
              fontsize=7, frameon=False)
    ax.set_title("trajectory (o nodes, x jammers)")
    ax.set_aspect("equal")


def block_mean(values: np.ndarray, block: int) -> np.ndarray:
    """Mean over consecutive blocks of ``block`` rows (the last block may be shorter)."""
    n = values.shape[0]
    if n == 0:
        return values
    idx = np.arange(0, n, block)
    return np.add.reduceat(values, idx, axis=0) / np.diff(np.append(idx, n))[:, None]


def plot_episode(world: GridMap, node_cells, jammer_cells, cells: np.ndarray, cumulative_mb: np.ndarray,
                 ratios: np.ndarray, out: str | Path, title: str = "", block: int = 12) -> Path:
    fig, axes = plt.subplots(1, 3, figsize=(16, 5), gridspec_kw={"width_ratios": [1, 1.3, 1.4]})
    draw_map(axes[0], world, node_cells, jammer_cells, np.asarray(cells))
    n = cumulative_mb.shape[1] if cumulative_mb.ndim == 2 else len(node_cells)
    slots = np.arange(1, cumulative_mb.shape[0] + 1)
    for i in range(n):
        axes[1].plot(slots, cumulative_mb[:, i], label=f"node {i + 1}")
    axes[1].set_xlabel("communication slot")
    axes[1].set_ylabel("cumulative data collected (Mb)")
    axes[1].legend(fontsize=8)
    axes[1].set_title("cumulative data per node")
    means = block_mean(np.asarray(ratios), block)
    bottom = np.zeros(means.shape[0])
    x = np.arange(means.shape[0]) * block
    for i in range(n):
        axes[2].bar(x, means[:, i], width=block * 0.9, bottom=bottom, align="edge", label=f"node {i + 1}")
        bottom += means[:, i]
    axes[2].set_xlabel(f"communication slot (mean over every {block})")
    axes[2].set_ylabel("bandwidth ratio")
    axes[2].set_ylim(0, 1)
    axes[2].legend(fontsize=7, ncol=2)
    axes[2].set_title("bandwidth allocation ratio")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_eval(results: list[dict], out: str | Path, title: str = "") -> Path:
    """``hdrl eval --plot``: per layout (``file``, else ``scenario``) the mean reward of the planner
    and of each reference on the same episodes, with their standard deviations and the reward
    ceiling (a tick above each group)."""
    series = {results[0].get("algo", "planner"): [r["reward"] for r in results]}
    for name in results[0].get("references", {}):
        series[name] = [r["references"][name]["reward"] for r in results]
    return plot_rewards([r.get("file") or r["scenario"] for r in results], series,
                        [r.get("ceiling") for r in results], out,
                        title or f"{results[0]['episodes']} noise-free episodes per layout")


def plot_rewards(labels: list[str], series: dict[str, list[dict]], ceilings: list, out: str | Path,
                 title: str) -> Path:
    """Grouped bars: per layout (``labels``) each planner's mean reward (``series``: name -> one
    ``{"mean", "std"}`` per layout) with its standard deviation, and the reward ceiling of each
    layout as a dashed tick (where every one is known)."""
    names = list(series)
    width = 0.8 / len(names)
    x = np.arange(len(labels))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.1 * len(labels) + 2), 3.6), dpi=130)
    for k, name in enumerate(names):
        ax.bar(x + (k - (len(names) - 1) / 2) * width, [s["mean"] for s in series[name]], width,
               yerr=[s["std"] for s in series[name]], capsize=2, label=name)
    if all(c is not None for c in ceilings):
        ax.hlines(ceilings, x - 0.4, x + 0.4, colors="k", linestyles="dashed", linewidth=1, label="ceiling")
    ax.axhline(0, color="#888888", linewidth=0.6)
    slanted = len(labels) > 4 or max(len(label) for label in labels) > 12  # long names would overlap
    ax.set_xticks(x, labels, rotation=30 if slanted else 0, ha="right" if slanted else "center", fontsize=8)
    ax.set_ylabel("mean reward per episode")
    ax.set_title(textwrap.fill(title, 90), fontsize=9)
    ax.legend(fontsize=7, ncol=len(names) + 1, loc="lower left")
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out
