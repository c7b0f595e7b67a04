"""pmp: gesture formation with the Passive Motion Paradigm, from Python.

Virtual force fields pull on an internal model of the body; their task-space forces are mapped
onto the joints through the transpose Jacobian, summed, and gated by a terminal-attractor
signal Γ(t) that ends the gesture exactly at its deadline. No inverse kinematics, no
optimisation. This package calls pmp's Rust crates:

- :class:`Robot` and :class:`Chain`: URDF robots (or the paper's 7-DoF arm), forward
  kinematics and Jacobians, one posture or a batch;
- :func:`reach`: covert PMP reaches to a batch of targets, on all cores, without the GIL;
- :func:`run_scenario` / :func:`run_scenario_str`: scenario files (see ``scenarios/README.md``);
- :class:`Scene`: a gesture composed in Python, fields defined in Python included;
- :class:`Observer`: which candidate goal a partner reaches for, updated sample by sample;
- :mod:`pmp.support`: support polygons in plain Python (a hull, a clearance), for checks that
  must not rest on pmp's own balance code.

Errors are :class:`InputError` (a ``ValueError``) for bad input, :class:`GestureError` (a
``RuntimeError``) for a gesture that failed while running, ``OSError`` for unreadable files.
"""

from ._pmp import (
    Chain,
    Controller,
    GestureError,
    InputError,
    Observer,
    Robot,
    __version__,
    reach,
    run_scenario,
    run_scenario_str,
)
from ._scene import Scene

__all__ = [
    "Chain",
    "Controller",
    "GestureError",
    "InputError",
    "Observer",
    "Robot",
    "Scene",
    "__version__",
    "reach",
    "run_scenario",
    "run_scenario_str",
]
