"""Grasp planner: contacts, friction cones, wrench-space quality, collision.

Collision queries (``planner.collision``, the only user of python-fcl) and
analytic contact frames (``planner.contacts.geometry``) are imported from
their modules; the numeric core is re-exported here.
"""

from planner.quality.metrics import (
    HullResult,
    degeneracy_reason,
    epsilon_quality,
    force_closure,
    hull_task_scale,
    task_wrench_scale,
    volume_quality,
    wrench_hull,
)
from planner.quality.wrench import friction_cone_wrenches

__all__ = [
    "HullResult",
    "degeneracy_reason",
    "epsilon_quality",
    "force_closure",
    "friction_cone_wrenches",
    "hull_task_scale",
    "task_wrench_scale",
    "volume_quality",
    "wrench_hull",
]
