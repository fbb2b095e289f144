"""Planning: action stacks for processed paths, chosen backwards from each segment's end.

``Planner(tables).plan(points, flags)`` plans a whole path segment by segment; ``plan_segment``
plans one segment from the state actually reached (incremental planning); ``plan_batch`` plans many
characters' next segments at once (``BatchPlan``: ``stacks()`` reads them back as arrays,
``plans()`` as objects). Both drivers run on one core: see docs/architecture.md.
"""

from .batch import BatchPlan, BatchPlanner, CharacterBatch, PathTable
from .model import Action, CharacterState, Plan, PlanningError, Segment, SegmentPlan
from .planner import Planner, plan_path
from .stacks import Stacks

__all__ = ["Action", "BatchPlan", "BatchPlanner", "CharacterBatch", "CharacterState", "PathTable", "Plan", "Planner",
           "PlanningError", "Segment", "SegmentPlan", "Stacks", "plan_path"]
