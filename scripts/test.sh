#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs what the PyBullet bridge needs into
# .venv (idempotent, fast when already there), then runs every test with the bridge for real.
set -euo pipefail
cd "$(dirname "$0")/.."
SPECREPAIR_PYTHON="$(adapters/pybullet/setup.sh)"
export SPECREPAIR_PYTHON
echo "pybullet interpreter: $SPECREPAIR_PYTHON"
cargo test --release "$@"
