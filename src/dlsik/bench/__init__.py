"""Benchmarks against the peers, importable so that ``dlsik bench`` runs from an installed package."""

__all__: list[str] = []
