"""Runtime for many characters: budgeted scheduling, the per-character locomotion interface, crowds."""

from .agent import Agent, Status
from .crowd import CrowdResult, random_point, run_crowd
from .scheduler import FrameStats, Job, Priority, Scheduler

__all__ = ["Agent", "CrowdResult", "FrameStats", "Job", "Priority", "Scheduler", "Status", "random_point",
           "run_crowd"]
