"""Training presets: ``paper`` (Table 4 and Algorithm 1 exactly) and ``default`` (our best measured
settings), as YAML overlays in ``config/presets/`` applied before the user's ``--set`` overrides."""

from __future__ import annotations

import json

from .. import PACKAGE_DIR
from hdrl_interfaces.config import ConfigError, read_yaml

PRESETS = ("default", "paper")


def preset_path(name: str):
    return PACKAGE_DIR / "config" / "presets" / f"{name}.yaml"


def _flatten(prefix: str, value, out: list[str]) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    else:
        out.append(f"{prefix}={json.dumps(value)}")  # JSON is YAML: the override parser reads it back


def as_overrides(data: dict) -> list[str]:
    """A nested mapping as ``KEY=VALUE`` overrides: ``{"a": {"b": 1}}`` -> ``["a.b=1"]``."""
    out: list[str] = []
    _flatten("", data, out)
    return out


def preset_overrides(name: str) -> list[str]:
    """The preset as ``KEY=VALUE`` overrides."""
    if name not in PRESETS:
        raise ConfigError([f"--preset {name}: unknown preset; choose one of {', '.join(PRESETS)}"])
    return [o for o in as_overrides(read_yaml(preset_path(name), allow_empty=True) or {}) if not o.endswith("={}")]
