"""locomo: animation-driven locomotion with locomotion planning.

The pipeline, one package a stage::

    animset/     YAML animation sets: strict loader with positions, schema, model
    validate/    rules and findings (text, json, github, sarif, junit)
    compile/     tables the planner reads (JSON / npz)          [issue 3]
    navigation/  levels, A*, funnel, path processing             [issue 4]
    planning/    action stacks chosen backwards from the goal    [issue 5]
    execution/   playing action stacks frame by frame            [issue 6]
    runtime/     many characters under a frame budget           [issue 7]
"""

__version__ = "0.1.0"
