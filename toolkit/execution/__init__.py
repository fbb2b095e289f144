"""Execution: playing action stacks frame by frame, with adjustments, re-planning and foot IK."""

from .executor import Executor, Frame, Obstacle, Simulation, simulate
from .ik import IkResult, two_bone_ik

__all__ = ["Executor", "Frame", "IkResult", "Obstacle", "Simulation", "simulate", "two_bone_ik"]
