"""Validation: prove an animation set sound, as findings with file, line and column."""

from __future__ import annotations

from .config import Config, find_config, load_config
from .engine import (
                     FileResult,
                     Report,
                     collect_files,
                     load_animset,
                     validate_document,
                     validate_file,
                     validate_paths,
                     validate_text,
)
from .rules import RULES, explain, rule_id

__all__ = ["Config", "FileResult", "Report", "RULES", "collect_files", "explain", "find_config",
           "load_animset", "load_config", "rule_id", "validate_document", "validate_file",
           "validate_paths", "validate_text"]
