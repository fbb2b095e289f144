"""Runtime for many characters: budgeted scheduling, the per-character locomotion interface, crowds."""

from .agent import Agent, Status
from .crowd import CrowdResult, RandomPoints, random_point, run_crowd
from .paths import PathCosts, PathJob, PathSearches
from .scheduler import FrameStats, Job, Priority, Scheduler
from .stacks import BatchStackPlanner, SequentialStackPlanner, StackPlanner, StackRequest

__all__ = ["Agent", "BatchStackPlanner", "CrowdResult", "FrameStats", "Job", "PathCosts", "PathJob", "PathSearches",
           "Priority", "RandomPoints", "Scheduler", "SequentialStackPlanner", "StackPlanner", "StackRequest", "Status",
           "random_point", "run_crowd"]
