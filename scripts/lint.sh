#!/usr/bin/env bash
# The lint step, in CI (scripts/test.sh) and in the pre-commit hooks (.pre-commit-config.yaml):
# ruff, mypy strict on p2p_core, p2p_plugins and p2p_flows ([tool.mypy] in pyproject.toml),
# and import-linter's layer contracts. Name steps to run only those: scripts/lint.sh mypy
set -euo pipefail
cd "$(dirname "$0")/.."
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(ruff mypy imports)
for step in "${steps[@]}"; do
  case "$step" in
    ruff) echo "== ruff"; .venv/bin/ruff check . ;;
    mypy) echo "== mypy p2p_core p2p_plugins p2p_flows"; .venv/bin/mypy ;;
    imports) echo "== import-linter"; .venv/bin/lint-imports ;;
    *) echo "scripts/lint.sh: unknown step '$step' (ruff, mypy, imports)" >&2; exit 2 ;;
  esac
done
