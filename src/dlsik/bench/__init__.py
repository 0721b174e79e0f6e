"""Benchmarks against the peers, importable so that ``dlsik bench`` runs from an installed package."""

__all__: list[str] = []

from dlsik._namespace import public_dir as _public_dir  # last: dir() lists __all__, not the helpers

__dir__ = _public_dir(__name__)
