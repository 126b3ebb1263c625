"""rehab_layout: cobot stations for upper-limb rehabilitation, from Python."""

from ._native import (
    NoSolution as NoSolution,
    Robot as Robot,
    Station as Station,
    __version__ as __version__,
    optimise as optimise,
    place as place,
    presets as presets,
    read_session as read_session,
    report as report,
    simulate as simulate,
    workspace_map as workspace_map,
)
