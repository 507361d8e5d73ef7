# Quality gates on every commit (`pre-commit install` once; `make check` runs the same checks on the whole tree).
# Versions are those pinned in environment.lock: keep them equal when the lock changes.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.7
    hooks:
      - id: ruff-check
      - id: ruff-format
  - repo: https://github.com/kynan/nbstripout
    rev: 0.9.2
    hooks:
      - id: nbstripout
        args: [--keep-id]
