#!/usr/bin/env bash
# README command 1: create/reuse .venv, install the project, run the main job. Arguments are passed on.
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh" ""
cd "$ROOT"
exec "$VENV/bin/python" -m tuner run "$@"
