#!/usr/bin/env bash
# Set up, then lint, type-check, check the layers, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The browser tests (3D viewer, web app) need Debian's chromium and its driver; install them
# where we may.
if { [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; } && [ "$(id -u)" = 0 ] \
    && command -v apt-get >/dev/null; then
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium \
    chromium-driver) \
    >/tmp/p2p-apt.log 2>&1 || echo "note: chromium not installed; browser tests will skip"
fi
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 HF_HUB_OFFLINE=1 TRANSFORMERS_OFFLINE=1
export PREFECT_HOME="${PREFECT_HOME:-$(mktemp -d)}" PREFECT_SERVER_ANALYTICS_ENABLED=false
export PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS=90
bash scripts/lint.sh  # ruff, mypy (strict: core, plugins, flows), import-linter
# Two workers (the machines have two cores), each test file on one worker, so module
# fixtures and per-process caches stay shared within a file (here: 13.3 min against 17.7 in
# one process; work stealing per test took 14.1). Pass -n 0 to run in one process.
echo "== pytest"; .venv/bin/pytest -q -n 2 --dist loadfile "$@"
