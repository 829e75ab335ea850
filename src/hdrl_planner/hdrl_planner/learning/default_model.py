"""Old home of the shipped model's path: re-exports :mod:`.learned` (``DEFAULT_MODEL``, ``default_model_path``)."""

from .learned import DEFAULT_MODEL, default_model_path  # noqa: F401
