# Hooks for working on locomo itself: `pip install pre-commit && pre-commit install`.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.6.9
    hooks:
      - id: ruff
  - repo: local
    hooks:
      - id: locomo-lint
        name: locomo lint (bundled animation sets)
        entry: locomo lint animsets
        language: system
        pass_filenames: false
        files: ^animsets/.*\.ya?ml$
