"""Planning: action stacks for processed paths, chosen backwards from each segment's end.

``Planner(tables).plan(points, flags)`` plans a whole path segment by segment; ``plan_segment``
plans one segment from the state actually reached (incremental planning).
"""

from .model import Action, CharacterState, Plan, Segment, SegmentPlan
from .planner import Planner, PlanningError, plan_path

__all__ = ["Action", "CharacterState", "Plan", "Planner", "PlanningError", "Segment", "SegmentPlan", "plan_path"]
