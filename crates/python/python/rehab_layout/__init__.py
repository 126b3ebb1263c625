"""rehab_layout: cobot stations for upper-limb rehabilitation, from Python.

The rehab-layout libraries (kinematics, manipulability, layout search, workspace maps,
exercise sessions) with numpy arrays in and out, in SI units and radians. Reports are the
dicts that ``rehab-layout ... --json`` prints. Bad input raises ``ValueError`` with the
library's message; an inverse-kinematics target without a solution raises ``NoSolution``.
"""

from ._native import (
    NoSolution,
    Robot,
    Station,
    __version__,
    optimise,
    place,
    presets,
    read_session,
    report,
    simulate,
    workspace_map,
)

__all__ = [
    "NoSolution",
    "Robot",
    "Station",
    "__version__",
    "optimise",
    "place",
    "presets",
    "read_session",
    "report",
    "simulate",
    "workspace_map",
]
