#!/usr/bin/env bash
# The README's second command: set up, then the checks (ruff lint + import order, mypy) and the
# whole test suite (slow validations included). Exits non-zero if any of them fails; every part
# runs, so one failure does not hide another.
set -uo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh || exit 1
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST  # tests/conftest.py sets it too, and a fresh domain
rc=0
echo "== ruff check"
.venv/bin/ruff check . || rc=1
echo "== mypy (configuration: pyproject.toml [tool.mypy])"
.venv/bin/mypy || rc=1
echo "== pytest"
.venv/bin/python -m pytest "$@"
prc=$?
[ $prc -ne 0 ] && exit $prc
exit $rc
