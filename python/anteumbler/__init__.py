"""Anteumbler: the ray-traced RF evaluation bench from Python.

The same functions as the ``anteumbler`` command line, with the same names, units (SI;
angles in radians unless a name ends in ``_deg``) and one-line error messages, raised as
:class:`AnteumblerError`; arrays are numpy arrays. Long work releases the GIL, so threads
(and Dask workers) run in parallel.

>>> import anteumbler as au
>>> hall = au.Scene.builtin("hall")
>>> p = au.paths(hall, (1.0, 2.0, 1.5), (6.0, 4.0, 1.2))
>>> p.delay_s.shape == p.a.shape
True
"""
from ._anteumbler import (
    AnteumblerError,
    Antenna,
    Capture,
    Paths,
    RadioMap,
    Scene,
    __version__,
    antenna,
    audit,
    code_version,
    csi,
    estimate,
    evaluate,
    fit_projection,
    intersect_planes,
    list_units,
    merge,
    paths,
    radiomap,
    read_dat,
    state_power_ratios,
    write_dat,
)

__all__ = [
    "AnteumblerError",
    "Antenna",
    "Capture",
    "Paths",
    "RadioMap",
    "Scene",
    "__version__",
    "antenna",
    "audit",
    "code_version",
    "csi",
    "estimate",
    "evaluate",
    "fit_projection",
    "intersect_planes",
    "list_units",
    "merge",
    "paths",
    "radiomap",
    "read_dat",
    "state_power_ratios",
    "write_dat",
]
