"""The errors of a stored map, all from the :class:`dlsik.DlsikError` tree.

- :class:`MapMismatchError` (an :class:`~dlsik.InputError`): the folder holds a map of other
  settings, or data that is not a dlsik map; it is never overwritten.
- :class:`MapDamagedError` (an :class:`~dlsik.InputError`): a map whose layout (metadata,
  coordinates, attributes) is damaged or crafted, so no block can be trusted; or, for
  :func:`dlsik.reach.load`, a map with damaged blocks (a run of ``compute`` with the same
  settings recomputes them).
- :class:`MapBusyError`: another live process is writing the map.
- :class:`MapAccessError` (also an :class:`OSError`): the system refused to read or write the
  map's folder (``dlsik reach`` exits 3).
"""

from __future__ import annotations

from dlsik.errors import DlsikError, InputError

__all__ = ["MapAccessError", "MapBusyError", "MapDamagedError", "MapMismatchError"]


class MapMismatchError(InputError):
    """An existing map was made with other settings (or is not a dlsik map)."""


class MapDamagedError(InputError):
    """A stored map is damaged or crafted: its layout does not match what its settings imply."""


class MapBusyError(DlsikError):
    """Another live process (named in the message) is writing the map."""


class MapAccessError(DlsikError, OSError):
    """The operating system refused to read or write the map's folder (permissions, not a folder, ...)."""
