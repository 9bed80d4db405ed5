# The same checks as CI's lint step (scripts/lint.sh), with the project's own tools from
# .venv/ (bash scripts/setup.sh first): nothing is downloaded. Set up once with
#   pre-commit install
# and run by hand with `pre-commit run --all-files`. Each hook checks the whole tree, as CI
# does (ruff takes 0.1 s, mypy 10-15 s with its cache and about a minute without,
# import-linter a second).
minimum_pre_commit_version: "4.4.0"  # language: unsupported (formerly system)
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: scripts/lint.sh ruff
        language: unsupported
        pass_filenames: false
        types_or: [python, pyi, toml]
      - id: mypy
        name: mypy (strict, p2p_core p2p_plugins p2p_flows)
        entry: scripts/lint.sh mypy
        language: unsupported
        pass_filenames: false
        types_or: [python, pyi, toml]
      - id: import-linter
        name: import-linter (layers)
        entry: scripts/lint.sh imports
        language: unsupported
        pass_filenames: false
        types_or: [python, toml]
