"""Compliance methods: each computes the 6x6 Cartesian compliance at a frame.

A method is a function ``(robot, state, frame, reference_frame) -> (C, joint_compliance,
details)``; :data:`METHODS` maps the public names to them.
"""

from __future__ import annotations

from .components import components_compliance
from .joints import joints_compliance
from .msa import msa_compliance
from .vjm import vjm_compliance

METHODS = {"joints": joints_compliance, "vjm": vjm_compliance, "msa": msa_compliance,
           "components": components_compliance}
#: Methods specified but not implemented yet (their issues add them to METHODS).
PLANNED: tuple[str, ...] = ()
