"""Execution: playing action stacks frame by frame, with adjustments, re-planning and foot IK."""

from .batch import BatchExecutor, BatchResult
from .executor import Executor, Frame, Obstacle, Simulation, simulate
from .ik import IkResult, two_bone_ik

__all__ = ["BatchExecutor", "BatchResult", "Executor", "Frame", "IkResult", "Obstacle", "Simulation", "simulate",
           "two_bone_ik"]
