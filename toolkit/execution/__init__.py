"""Execution: playing action stacks frame by frame, with adjustments, re-planning and foot IK.

``playback`` holds the per-clip rules (profiles, warps, speed-scale ramp, feet, IK) that the single
executor, the batch executor and the runtime's agents all play by.
"""

from .batch import BatchExecutor, BatchResult, BatchTrace
from .executor import Executor, Frame, Obstacle, Simulation, simulate
from .ik import IkArrays, IkResult, two_bone_ik, two_bone_ik_arrays
from .playback import Leg, Profile, Rules

__all__ = ["BatchExecutor", "BatchResult", "BatchTrace", "Executor", "Frame", "IkArrays", "IkResult", "Leg",
           "Obstacle", "Profile", "Rules", "Simulation", "simulate", "two_bone_ik", "two_bone_ik_arrays"]
