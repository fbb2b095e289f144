"""The quality judge: corpora of scenarios, run in parallel, measured honestly, summarised and judged.

``evaluate(animsets, ...)`` runs the corpora on each set (``run``: plan, play, ``metrics.measure``),
summarises per set, checks the thresholds and an optional baseline (``judge``), and draws the
coverage atlas (``atlas``); ``report`` renders it as text, JSON, JUnit or HTML. Scenarios run in
local processes or on a Dask cluster (``parallel``), with the same results in the same order.
"""

from .corpora import CORPORA, Scenario, scenario_from_id
from .evaluate import Evaluation, evaluate
from .judge import DEFAULT_THRESHOLDS, Failure, Threshold, find_thresholds
from .metrics import METRIC_NAMES, METRICS
from .run import ScenarioResult, run_scenario

__all__ = ["CORPORA", "DEFAULT_THRESHOLDS", "Evaluation", "Failure", "METRICS", "METRIC_NAMES", "Scenario",
           "ScenarioResult", "Threshold", "evaluate", "find_thresholds", "run_scenario", "scenario_from_id"]
