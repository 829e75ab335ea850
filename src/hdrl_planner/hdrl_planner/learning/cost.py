"""Network cost table (the paper's Table 5 columns "Saved network size" and "FLOPS of the actor networks").

For each algorithm and hidden size h this counts

* ``params``: trainable parameters of the online actors and critics (targets excluded);
* ``actor_flops``: multiply-accumulates of the actor networks' Linear layers for one flight period:
  TBH = upper actor once + lower actor M = 4 times; TBJN = the joint actor once; TDMA = the upper
  actor once (its bandwidth rule is not a network).  Counted with
  :class:`torch.utils.flop_counter.FlopCounterMode`, which reports 2 FLOPs per multiply-accumulate for
  ``addmm``/``mm``, hence the division by 2 (checked against the closed form in the tests).  With the
  paper's dimensions (MODEL.md 8: upper in 1740 / out 6, lower in 1744 / out 7, joint in 1740 /
  out 34) this reproduces Table 5 exactly, e.g. TBJN h = 128: 1740*128 + 128*128 + 128*34 = 243456;
* ``saved_bytes``: length of ``torch.save`` of the online actors' and critics' ``state_dict``s (what a
  UAV would deploy/store: float32 weights and biases plus the zip container);
* ``checkpoint_bytes`` (optional, slower): length of the learners' full training checkpoints
  (:meth:`Learner.save`: networks, target networks, Adam first and second moments, generators).

Our reading of the paper's "Saved network size (bit)" (MODEL.md leaves it open): its TBJN column
fits 16 * P + const for all four sizes, P = actor + critic parameters at the paper's dims, and equals
our TBJN ``checkpoint_bytes`` plus exactly 65,418 at every hidden size (torch 2.13 here, 1.9.1
there); the TBH column is within 0.5 % of ours (+66.8e3 .. +81.3e3, so its dims differ slightly).
16 per parameter is four float32 copies (network, target, Adam m, Adam v) in *bytes*: the paper's
number is most likely the byte size of a full DDPG training checkpoint, labelled "bit".  Compare
``paper_saved_bits`` with ``checkpoint_bytes``, not with ``saved_bytes``.
"""

from __future__ import annotations

import io

import torch
from torch import nn
from torch.utils.flop_counter import FlopCounterMode

from .algorithms import ALGOS, LevelSpec, algorithm_class  # noqa: F401  (LevelSpec: its old home)
from .networks import DiscreteQNetwork, GaussianActor, QNetwork, mlp_actor

ALGORITHMS = ALGOS  # the names, in the registry's order
HIDDEN_SIZES = (128, 256, 512, 1024)
PAPER_DIMS = {"upper": 1740, "lower": 1744}  # MODEL.md 8

# Table 5 of the paper: (algorithm, hidden) -> (average reward, converged range, saved size "bit", FLOPs)
PAPER_TABLE5 = {
    ("tbjn-ddpg", 1024): (1010.45, "2100-2400", 91_856_566, 2_865_152),
    ("tbjn-ddpg", 512): (970.31, "2100-2400", 37_584_566, 1_170_432),
    ("tbjn-ddpg", 256): (916.41, "1900-2200", 16_740_022, 519_680),
    ("tbjn-ddpg", 128): (846.57, "2000-2300", 7_890_486, 243_456),
    ("tbh-ddpg", 1024): (1020.44, "1300-1600", 181_991_448, 14_202_880),
    ("tbh-ddpg", 512): (1018.45, "1200-1500", 74_274_456, 5_790_720),
    ("tbh-ddpg", 256): (1013.79, "1200-1500", 32_999_064, 2_567_680),
    ("tbh-ddpg", 128): (1009.91, "1100-1400", 15_506_968, 1_201_920),
}


def algorithm_levels(algo: str, upper_in: int, lower_in: int, num_options: int = 6,
                     num_nodes: int = 7, num_slots: int = 4) -> list[LevelSpec]:
    """The learners of ``algo`` (MODEL.md 9), as its class in the registry declares them."""
    try:
        cls = algorithm_class(algo)
    except ValueError:
        raise ValueError(f"unknown algorithm {algo!r}; expected one of {ALGORITHMS}") from None
    return cls.levels(upper_in, lower_in, num_options, num_nodes, num_slots)


def level_networks(spec: LevelSpec, hidden: int) -> tuple[nn.Module, dict[str, nn.Module]]:
    """(actor, {critic name: critic}) with the learners' architectures."""
    if spec.kind == "ddpg":
        return mlp_actor(spec.obs_dim, hidden, spec.action_dim), {
            "critic": QNetwork(spec.obs_dim, spec.action_dim, hidden)}
    if spec.kind == "sac_discrete":
        return mlp_actor(spec.obs_dim, hidden, spec.action_dim), {
            f"q{i}": DiscreteQNetwork(spec.obs_dim, spec.action_dim, hidden) for i in (1, 2)}
    if spec.kind == "sac_continuous":
        return GaussianActor(spec.obs_dim, spec.action_dim, hidden), {
            f"q{i}": QNetwork(spec.obs_dim, spec.action_dim, hidden) for i in (1, 2)}
    raise ValueError(f"unknown level kind {spec.kind!r}")


def actor_macs(actor: nn.Module, obs_dim: int) -> int:
    """Multiply-accumulates of one actor inference on one state (FlopCounterMode FLOPs / 2)."""
    counter = FlopCounterMode(display=False)
    with counter, torch.no_grad():
        actor(torch.zeros(1, obs_dim))
    flops = counter.get_total_flops()
    if flops % 2:
        raise AssertionError(f"odd FLOP count {flops}: not 2 per multiply-accumulate")
    return flops // 2


def linear_macs_closed_form(in_dim: int, hidden: int, out_dim: int) -> int:
    """The closed form the paper's Table 5 uses (MODEL.md 8): in*h + h*h + h*out."""
    return in_dim * hidden + hidden * hidden + hidden * out_dim


def _nbytes(obj) -> int:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getbuffer().nbytes


def checkpoint_bytes(spec: LevelSpec, hidden: int) -> int:
    """Bytes of a full learner checkpoint after one update (so the Adam moments exist)."""
    from .ddpg import DDPGConfig, DDPGLearner
    from .sac import SACConfig, SACLearner

    if spec.kind == "ddpg":
        learner = DDPGLearner(DDPGConfig(obs_dim=spec.obs_dim, action_dim=spec.action_dim, hidden=hidden))
    else:
        mode = "discrete" if spec.kind == "sac_discrete" else "continuous"
        learner = SACLearner(SACConfig(obs_dim=spec.obs_dim, action_dim=spec.action_dim, hidden=hidden,
                                       mode=mode))
    n = 2
    action = torch.zeros(n, spec.action_dim)
    action[:, 0] = 1.0
    learner.update({"obs": torch.zeros(n, spec.obs_dim), "action": action, "reward": torch.zeros(n),
                    "next_obs": torch.zeros(n, spec.obs_dim), "done": torch.zeros(n)})
    return _nbytes(learner.state_dict())


def cost_table(paper_dims: bool = True, feature_dims: dict[str, int] | None = None,
               hidden_sizes: tuple[int, ...] = HIDDEN_SIZES, algorithms: tuple[str, ...] = ALGORITHMS,
               measure_saved: bool = True, measure_checkpoint: bool = False) -> list[dict]:
    """One row per (algorithm, hidden size).

    ``paper_dims=True``: input sizes 1740 / 1744 (MODEL.md 8).  Otherwise ``feature_dims``
    ``{"upper": F, "lower": F + 4}``; when that is None, the default :class:`ObservationEncoder`'s.
    Keys: algo, hidden, upper_in, lower_in, params, actor_flops, saved_bytes (None when not
    measured), checkpoint_bytes (None unless ``measure_checkpoint``), and where Table 5 has the row:
    paper_actor_flops, paper_saved_bits, paper_average_reward, paper_converged.
    """
    if paper_dims:
        dims = dict(PAPER_DIMS)
    elif feature_dims is not None:
        dims = {"upper": int(feature_dims["upper"]), "lower": int(feature_dims["lower"])}
    else:
        from .encoder import ObservationEncoder

        enc = ObservationEncoder()
        dims = {"upper": enc.feature_dim, "lower": enc.lower_feature_dim(4)}
    rows = []
    for algo in algorithms:
        for hidden in hidden_sizes:
            levels = algorithm_levels(algo, dims["upper"], dims["lower"])
            params = flops = 0
            saved: dict[str, dict] = {}
            for spec in levels:
                actor, critics = level_networks(spec, hidden)
                params += sum(p.numel() for m in (actor, *critics.values()) for p in m.parameters())
                flops += spec.inferences * actor_macs(actor, spec.obs_dim)
                saved[f"{spec.name}_actor"] = actor.state_dict()
                saved.update({f"{spec.name}_{k}": m.state_dict() for k, m in critics.items()})
            row = {"algo": algo, "hidden": hidden, "upper_in": dims["upper"], "lower_in": dims["lower"],
                   "params": params, "actor_flops": flops,
                   "saved_bytes": _nbytes(saved) if measure_saved else None,
                   "checkpoint_bytes": (sum(checkpoint_bytes(s, hidden) for s in levels)
                                        if measure_checkpoint else None)}
            paper = PAPER_TABLE5.get((algo, hidden)) if paper_dims else None
            if paper is not None:
                row.update(paper_average_reward=paper[0], paper_converged=paper[1],
                           paper_saved_bits=paper[2], paper_actor_flops=paper[3])
            rows.append(row)
    return rows


def format_table(rows: list[dict]) -> str:
    """A plain-text rendering of :func:`cost_table`'s rows."""
    head = f"{'algo':<10} {'h':>5} {'params':>10} {'actor MACs':>11} {'paper MACs':>11} " \
           f"{'saved B':>11} {'ckpt B':>11} {'paper bit':>11}"
    lines = [head, "-" * len(head)]
    for r in rows:
        def f(key):
            v = r.get(key)
            return "-" if v is None else str(v)
        lines.append(f"{r['algo']:<10} {r['hidden']:>5} {r['params']:>10} {r['actor_flops']:>11} "
                     f"{f('paper_actor_flops'):>11} {f('saved_bytes'):>11} {f('checkpoint_bytes'):>11} "
                     f"{f('paper_saved_bits'):>11}")
    return "\n".join(lines)


if __name__ == "__main__":  # python -m hdrl_planner.learning.cost
    print("Paper dims (MODEL.md 8):")
    print(format_table(cost_table(paper_dims=True, measure_checkpoint=True)))
    print("\nOur encoder's dims:")
    print(format_table(cost_table(paper_dims=False, measure_checkpoint=True)))
