"""overcast: bake, convert, audit and sample baked ambient lighting from Python.

The same library code as the ``overcast`` command line, so the same inputs give the same numbers
and the same bytes::

    import overcast, numpy as np
    report = overcast.bake("level.gltf", "level.ovc", spacing=1.0, progress=lambda phase, f: True)
    level = overcast.open("level.ovc")
    level.sample(np.array([[0, 1, 0, 0, 1, 0]], np.float32))   # (N, 6) in, (N, 3) irradiance out
    level.audit(budget="ps4")["fits"]
    level.probe_positions        # (N, 3) float32, a read-only view of the file's mapping

Errors raise overcast.Error, whose ``code``, ``module`` and ``exit_code`` are the command line's
(``overcast.Cancelled`` when a bake is stopped). Units: metres, and irradiance in overcast's units
(a uniform sky of radiance L gives pi L on an open up-facing point).
"""

from ._overcast import (
    Cancelled,
    Error,
    Level,
    __version__,
    audit,
    bake,
    convert,
    inspect,
    open,
    validate,
)

__all__ = [
    "Cancelled",
    "Error",
    "Level",
    "__version__",
    "audit",
    "bake",
    "convert",
    "inspect",
    "open",
    "validate",
]
