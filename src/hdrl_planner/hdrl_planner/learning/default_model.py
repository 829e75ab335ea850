"""The shipped default planner: TBH-DDPG actors (default preset) trained on randomised layouts (see models/README.md)."""

from __future__ import annotations

from pathlib import Path

from .. import PACKAGE_DIR

DEFAULT_MODEL = "tbh_ddpg_default.pt"


def default_model_path() -> Path:
    path = PACKAGE_DIR / "models" / DEFAULT_MODEL
    if not path.exists():
        raise FileNotFoundError(f"the shipped model {path} is missing; train one with `hdrl train` "
                                "or pass a model path")
    return path
