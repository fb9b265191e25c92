#!/usr/bin/env bash
# README command 2: create/reuse .venv, install the project with its test extra, run the whole suite.
# Extra arguments go to pytest. pytest's exit code 5 (no tests collected) is turned into a failure.
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh" test
cd "$ROOT"
set +e
"$VENV/bin/python" -m pytest "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "error: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
