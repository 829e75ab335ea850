"""What an actors file is, without importing torch (issue 8): file checks, the zip archive and its
CRCs, and the metadata of ``HierarchicalAgent.export_actors`` (format, algorithm, dims, inputs) read from the
archive's pickle with tensors replaced by shape stubs.  A file that is not a model, or a model
trained for another scenario, is refused in well under a second (importing torch takes 1-3 s);
:func:`hdrl_planner.learning.learned.read_actors` loads the weights afterwards.  What an algorithm's
file must hold (a lower actor or not, DDPG or SAC actors) is read off its class in the registry
(:data:`hdrl_planner.learning.algorithms.ALGORITHMS`), which imports no torch either."""

from __future__ import annotations

import os
import pickle
import stat
import zipfile
from pathlib import Path
from typing import Any

from hdrl_interfaces.config import IMAGE_NODES, ConfigError, layout_node_counts
from hdrl_interfaces.inputs import short
from .. import PACKAGE_DIR
from .algorithms import ALGORITHMS

MAX_MODEL_BYTES = 512 * 2**20  # an actors file is ~0.2-0.6 MB (hidden 128); the largest config's is < 200 MB
FORMAT = "hdrl-actors-1"
SHIPPED_MODELS_DIR = PACKAGE_DIR / "models"  # see its README.md
SHIPPED_PREFIX = "tbh_ddpg_"


class _TensorStub:
    """Stands for a tensor or storage in the metadata pickle (never used as one)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args = args

    def __setstate__(self, state: Any) -> None:
        self.state = state


def _stub_factory(*args: Any, **kwargs: Any) -> _TensorStub:
    return _TensorStub(*args)


class _MetaUnpickler(pickle.Unpickler):
    """Plain containers as themselves, anything from torch as a stub, everything else refused."""

    def find_class(self, module: str, name: str) -> Any:
        if module == "collections" and name == "OrderedDict":
            import collections

            return collections.OrderedDict
        if module == "torch" or module.startswith("torch."):
            return _stub_factory if not name[:1].isupper() or name.endswith("Storage") else _TensorStub
        raise pickle.UnpicklingError(f"global {module}.{name} is not allowed in an actors file")

    def persistent_load(self, pid: Any) -> Any:
        return None


def shipped_models() -> dict[str, Path]:
    """The shipped models by name: ``default`` for models/tbh_ddpg_default.pt, ``many_nodes``, ..."""
    return {p.stem.removeprefix(SHIPPED_PREFIX): p for p in sorted(SHIPPED_MODELS_DIR.glob("*.pt"))}


def shipped_model(name: str) -> Path | None:
    """The shipped model a bare name stands for (``many_nodes``, ``tbh_ddpg_many_nodes`` or
    ``tbh_ddpg_many_nodes.pt``), else None."""
    if not name or "/" in name or os.sep in name:
        return None
    return shipped_models().get(name.removesuffix(".pt").removeprefix(SHIPPED_PREFIX))


def resolve_actors_path(path) -> Path:
    """The actors file ``path`` stands for: the path itself, a run directory's actors.pt, or (where
    no such path exists) the shipped model of that name (:func:`shipped_model`).  ConfigError for a
    directory without actors.pt."""
    p = Path(path)
    if not p.exists() and (shipped := shipped_model(str(path))) is not None:
        return shipped
    if p.is_dir():
        if not (p / "actors.pt").is_file():
            if (p / "config.yaml").is_file():  # a training not finished (or stopped) yet
                others = [f.name for f in (p / "actors_best.pt", p / "actors_latest.pt") if f.is_file()]
                name = f"name {p / others[0]}, or " if others else ""
                raise ConfigError([f"{p}: a training run without actors.pt yet (it writes them at its last episode): "
                                   f"{name}write {p / 'actors_latest.pt'} from its last checkpoint with `hdrl train "
                                   f"--resume {p} --export-latest`"])
            raise ConfigError([f"{p}: is a directory, not a model file (a run directory must hold actors.pt)"])
        p = p / "actors.pt"
    return p


def read_actors_meta(path) -> tuple[Path, dict[str, Any]]:
    """(the file, its metadata dict: every entry but the weights) or ConfigError saying what it is."""
    p = resolve_actors_path(path)
    try:
        st = os.stat(p)
        if not stat.S_ISREG(st.st_mode):
            raise ConfigError([f"{p}: not a model file: not a regular file"])
        if st.st_size > MAX_MODEL_BYTES:
            raise ConfigError([f"{p}: not a model file: {st.st_size} bytes, larger than any actors file "
                               f"({MAX_MODEL_BYTES} bytes)"])
        with open(p, "rb") as f:
            head = f.read(64)
    except FileNotFoundError:
        names = ", ".join(shipped_models()) or "none"
        raise ConfigError([f"{p}: no such model file (the shipped models, by name: {names})"]) from None
    except OSError as exc:
        raise ConfigError([f"{p}: cannot read: {exc.strerror or exc}"]) from None
    if not head:
        raise ConfigError([f"{p}: not a model file: the file is empty"])
    if not head.startswith(b"PK\x03\x04"):  # torch.save writes a zip archive
        try:
            text = head.decode("utf-8")
            what = f"it is text ({short(text.splitlines()[0] if text.strip() else text)} ...)"
        except UnicodeDecodeError:
            what = "it is not a PyTorch zip archive"
        raise ConfigError([f"{p}: not a model file: {what}; an actors file is written by hdrl train (actors.pt)"])
    try:
        with zipfile.ZipFile(p) as zf:
            bad = zf.testzip()  # CRC of every member: ~1 ms for an actors file
            pkl = [n for n in zf.namelist() if n.endswith("/data.pkl") and n.count("/") == 1]
            raw = zf.read(pkl[0]) if pkl and not bad else b""
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, NotImplementedError) as exc:
        raise ConfigError([f"{p}: not a readable model file: the PyTorch zip archive is truncated or damaged "
                           f"({st.st_size} bytes; {str(exc)[:120]})"]) from None
    if bad:
        raise ConfigError([f"{p}: not a readable model file: damaged: {short(bad)} fails its CRC check"])
    if not raw:
        raise ConfigError([f"{p}: not a model file: a zip archive without the data.pkl of torch.save"])
    try:
        data = _MetaUnpickler(__import__("io").BytesIO(raw)).load()
    except Exception as exc:  # noqa: BLE001 - any unpickling failure means: not our file
        raise ConfigError([f"{p}: not an hdrl actors file: {str(exc)[:200] or type(exc).__name__}"]) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        if isinstance(data, dict) and "upper" in data and "algo" in data:
            what = "a training checkpoint, not an actors file (hdrl train --resume RUN --export-latest writes one)"
        else:
            what = (f"a PyTorch file but not an hdrl actors file (format {FORMAT}); it holds "
                    f"{short(type(data).__name__)}"
                    + (f" with keys {short(sorted(map(str, data))[:8])}" if isinstance(data, dict) else ""))
        raise ConfigError([f"{p}: {what}"])
    meta = {k: v for k, v in data.items() if not isinstance(v, (dict, _TensorStub)) or k in ("dims", "encoder_args")}
    problems = []
    algo = _algorithm(meta.get("algo"))
    if algo is None:
        problems.append(f"unknown algorithm {short(meta.get('algo'))}; this version knows {', '.join(ALGORITHMS)}")
    dims = meta.get("dims")
    keys = ("upper_in", "lower_in", "num_nodes", "num_slots")
    if not isinstance(dims, dict) or any(not isinstance(dims.get(k), int) or dims[k] < 1 for k in keys):
        problems.append(f"dims must hold positive integers {', '.join(keys)}, got {short(dims)}")
    needed = ["upper_actor", "encoder", "encoder_args"] + (["lower_actor"] if algo and algo.has_lower_actor() else [])
    missing = [k for k in needed if not isinstance(data.get(k), dict)]
    if missing:
        problems.append(f"missing entr{'ies' if len(missing) > 1 else 'y'} {', '.join(missing)}")
    mode = data.get("upper_mode")
    want_mode = algo.upper_learner() if algo else None
    if algo and mode is not None and mode != want_mode:
        problems.append(f"its actors are {short(mode)[1:-1] if isinstance(mode, str) else short(mode)} networks, "
                        f"but {meta['algo']} flies {want_mode} actors")
    hidden = data.get("hidden")
    if not isinstance(hidden, int) or isinstance(hidden, bool) or not 1 <= hidden <= 65_536:
        problems.append(f"hidden must be a positive integer, got {short(hidden)}")
    if not problems and isinstance(dims, dict):
        for level, key in (("upper_actor", "upper_in"), ("lower_actor", "lower_in")):
            if isinstance(data.get(level), dict) and "embed.weight" in data[level]:
                continue  # a per-node or per-option actor (networks.PerNodeActor / PerOptionActor) reads some columns
            shape = _first_weight_shape(data.get(level))
            if shape is not None and shape != (hidden, dims[key]):
                problems.append(f"its {level} takes {shape[1]} inputs, not the {dims[key]} its dims record")
    if problems:
        raise ConfigError([f"{p}: damaged or incompatible actors file ({describe_actors(meta)}): "
                           f"{'; '.join(problems)}"])
    return p, meta


def _algorithm(name: Any):
    """The registry's class of algorithm ``name`` (None for a name this version does not know)."""
    return ALGORITHMS.get(name) if isinstance(name, str) else None


def _first_weight_shape(state: Any) -> tuple[int, ...] | None:
    """The size of the first 2-D weight of a state dict of tensor stubs (torch._utils._rebuild_tensor_v2
    is called with (storage, offset, size, stride, ...))."""
    if not isinstance(state, dict):
        return None
    for name, t in state.items():
        if str(name).endswith("weight") and isinstance(t, _TensorStub) and len(t.args) > 2:
            size = tuple(t.args[2]) if isinstance(t.args[2], (tuple, list)) else None
            if size is not None and len(size) == 2:
                return size
    return None


def describe_actors(actors: dict[str, Any]) -> str:
    """What a model was trained for, in words (for error messages)."""
    d = actors.get("dims") or {}
    nodes = f"{d.get('num_nodes')} nodes"
    counts = learned_node_counts(actors)
    if counts not in ((IMAGE_NODES,), (d.get("num_nodes"),)):  # learned from other counts than it flies
        nodes = f"layouts of {', '.join(map(str, counts))} nodes (inputs for {nodes})"
    return (f"{actors.get('algo')} for {nodes} and {d.get('num_slots')} slots per period, "
            f"observation {d.get('upper_in')} upper / {d.get('lower_in')} lower inputs "
            f"({actors.get('upper_inputs', 'maps')} / {actors.get('lower_inputs', 'maps')})")


#: Upper actors (``agent.upper_actor``) none of whose weights depends on the node count.
NODE_POOLED_UPPER_ACTORS = ("per_option_land_pooled",)


def flies_any_node_count(meta: dict[str, Any]) -> bool:
    """Whether no weight of the model depends on the node count, so that it flies a scenario with
    any number of nodes: its upper actor pools the per-node inputs (``per_option_land_pooled``) and
    its split, where it is learned, is a per-node actor (``per_node``, networks.PerNodeActor).  Only
    an algorithm whose actors these settings choose (``configurable_actors``: TBH-DDPG, TDMA-DDPG)."""
    algo = _algorithm(meta.get("algo"))
    if not (algo and algo.configurable_actors) or str(meta.get("upper_actor_arch", "mlp")) not in NODE_POOLED_UPPER_ACTORS:
        return False
    return not algo.has_lower_actor() or str(meta.get("lower_actor_arch", "mlp")) == "per_node"


def agent_flies_any_node_count(algo: str, agent) -> bool:
    """:func:`flies_any_node_count` of the actors that ``algo`` trains with the agent config ``agent``
    (its ``upper_actor`` and ``lower_actor``): whether layouts of several node counts can train them."""
    return flies_any_node_count({"algo": algo, "upper_actor_arch": agent.upper_actor,
                                 "lower_actor_arch": agent.lower_actor})


def inputs_see_maps(algo: Any, upper_inputs: Any, lower_inputs: Any) -> bool:
    """Whether a level of ``algo`` reads the CNN map features (``agent.upper_inputs`` or, where the
    algorithm learns a split, ``agent.lower_inputs`` with ``maps``): their size is then fixed by the
    map size (2Y - 1)."""
    a = _algorithm(algo)
    return "maps" in str(upper_inputs) or (bool(a and a.has_lower_actor()) and "maps" in str(lower_inputs))


def fit_problem(source: str, meta: dict[str, Any], num_nodes: int, num_slots: int, map_size: int,
                where: str, hint: str | None = None) -> str | None:
    """Why a model with metadata ``meta`` cannot fly ``where`` (or None): node count (unless
    :func:`flies_any_node_count`), slots per period, and the map size where a level sees the maps
    (the CNN input is 2Y - 1 wide); the message ends with ``hint`` (default :func:`fit_hint`)."""
    d = meta["dims"]
    need = []
    if num_nodes != d["num_nodes"] and not flies_any_node_count(meta):
        need.append(f"{num_nodes} node{'s' if num_nodes != 1 else ''}")
    slots_differ = num_slots != d["num_slots"]
    if slots_differ:
        need.append(f"{num_slots} slots per period")
    uses_maps = inputs_see_maps(meta.get("algo"), meta.get("upper_inputs", "maps"), meta.get("lower_inputs", "maps"))
    enc = (meta.get("encoder_args") or {}).get("map_size")
    if uses_maps and isinstance(enc, int) and 2 * map_size - 1 != enc:
        need.append(f"a {map_size} x {map_size} map (the model's maps are {(enc + 1) // 2} x {(enc + 1) // 2})")
    if not need:
        return None
    return (f"{source}: the model does not fit {where}: it was trained as {describe_actors(meta)}; {where} has "
            + ", ".join(need) + f". {fit_hint(slots_differ) if hint is None else hint}")


def learned_node_counts(meta: dict[str, Any]) -> tuple[int, ...]:
    """The node counts of a model's training layouts: its ``learned_node_counts`` (written since
    2026-12-25: a folder's layouts, or one scenario's count), else those of its
    ``random_layout_nodes`` (:func:`~hdrl_interfaces.config.layout_node_counts`); an older file, or
    one with a broken entry: the images' 7."""
    def counts_of(key: str):
        counts = meta.get(key)
        ok = isinstance(counts, list) and counts and all(type(n) is int and n >= 1 for n in counts)
        return counts if ok else None

    learned = counts_of("learned_node_counts")
    if learned is not None:
        return tuple(sorted(set(learned)))
    return layout_node_counts(counts_of("random_layout_nodes") or [IMAGE_NODES])


#: The shipped planner (no model file given) flies these: the 7-node model below
#: :data:`MANY_NODES_FROM` nodes, the many-node one from there on (models/README.md: the two are
#: within about 1 of each other at 3 to 6 nodes, the 7-node model is 5-10 above at 8 and 9, the
#: many-node one 12 above at 10 and more beyond).
SHIPPED_7_NODES, SHIPPED_MANY_NODES = "tbh_ddpg_default.pt", "tbh_ddpg_many_nodes.pt"
MANY_NODES_FROM = 10


def shipped_planner_model(num_nodes: int | None = None) -> Path:
    """The shipped planner's model for a scenario of ``num_nodes`` nodes (None: the 7-node one)."""
    many = num_nodes is not None and num_nodes >= MANY_NODES_FROM
    return SHIPPED_MODELS_DIR / (SHIPPED_MANY_NODES if many else SHIPPED_7_NODES)


def _same_file(a, b: Path) -> bool:
    try:
        return Path(resolve_actors_path(a)).resolve() == b.resolve()
    except (ConfigError, OSError):
        return False


def node_count_note(meta: dict[str, Any], num_nodes: int, path=None) -> str | None:
    """A caution (or None) where a model that flies any node count flies ``num_nodes`` outside the
    range of counts it learned from: it flies them, but nothing measured it there.  None for the
    shipped planner's own model for that count (``path``: measured, models/README.md); else it
    names the shipped planner's model for ``num_nodes`` where that one learned from the count."""
    counts = learned_node_counts(meta)
    if not flies_any_node_count(meta) or counts[0] <= num_nodes <= counts[-1]:
        return None
    choice = shipped_planner_model(num_nodes)
    if path is not None and _same_file(path, choice):
        return None
    learned = str(counts[0]) if len(counts) == 1 else f"{counts[0]} to {counts[-1]}"
    note = (f"the model learned from layouts of {learned} nodes and flies {num_nodes} here; outside those "
            f"counts it can lose to greedy")
    try:
        c = learned_node_counts(read_actors_meta(choice)[1])
    except ConfigError:  # pragma: no cover - a damaged install
        return note
    if c[0] <= num_nodes <= c[-1]:
        name = choice.stem.removeprefix(SHIPPED_PREFIX)
        note += (f". The shipped planner flies {name} on {num_nodes} nodes (learned from {c[0]} to {c[-1]}; "
                 f"models/README.md)")
    return note


#: What to do about a model that does not fit (the end of :func:`fit_problem`'s message).
FIT_HINT = ("A model flies the slots per period it was trained for, and the node count too unless it pools the "
            "nodes (agent.upper_actor per_option_land_pooled, as the shipped model does)")


def fit_hint(slots_differ: bool) -> str:
    """:data:`FIT_HINT` and what to do; the shipped model is among the choices unless the slots per
    period differ (it flies 4)."""
    choices = ["train one for this scenario (hdrl train --scenario FILE)",
               "fly a reference planner (policy oracle, field or greedy)"]
    if not slots_differ:
        choices.insert(0, "fly the shipped model (no model file)")
    return f"{FIT_HINT}: {', '.join(choices[:-1])}, or {choices[-1]}"


def check_actors_fit(path, scenario, config) -> None:
    """ConfigError unless the actors file at ``path`` is a model that can fly ``scenario``."""
    p, meta = read_actors_meta(path)
    problem = fit_problem(str(path), meta, scenario.num_nodes, config.episode.slots_per_period,
                          scenario.world.size, f"scenario {scenario.name}")
    if problem:
        raise ConfigError([problem])
