# The checks of .ci/run, as pre-commit hooks: `pre-commit install` runs them before each commit,
# `pre-commit run --all-files` on the whole tree. They run the tools of the active environment
# (`pip install -e '.[test]'` pins ruff and brings mypy and pylint), so the hooks, CI and a
# developer's shell use the same versions and the settings of pyproject.toml. They only check;
# `ruff check --fix` and `ruff format` repair.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check
        language: system
        types: [python]
      - id: mypy
        name: mypy (strict on the core, see pyproject.toml)
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
      - id: duplicate-code
        name: duplicate code (pylint R0801, 6 or more similar lines)
        entry: pylint cdar
        language: system
        types: [python]
        pass_filenames: false
