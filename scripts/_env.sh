# Shared by scripts/run-main.sh and scripts/run-tests.sh: create or reuse .venv and install the
# project (editable) with the given extras when pyproject.toml changed since the last install.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${AUV_VENV:-$ROOT/.venv}"
EXTRAS="${1:-}"
PY="${PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
STAMP="$VENV/.installed-$(sha256sum "$ROOT/pyproject.toml" | cut -c1-16)${EXTRAS:+-$EXTRAS}"
if [ ! -f "$STAMP" ]; then
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -e "$ROOT${EXTRAS:+[$EXTRAS]}" 2> >(grep -v "is ignored: it is neither a file nor a directory" >&2)
  touch "$STAMP"
fi
# tf2_msgs (/tf, /tf_static) has no wheel: build it from interfaces/tf2_msgs once per venv and
# version of its sources (about 30 s; scripts/build_interfaces.py says why and how). Without a
# C/C++ compiler the build is skipped with a warning and everything else works without /tf.
TF2_STAMP="$VENV/.tf2_msgs-$(find "$ROOT/scripts/build_interfaces.py" "$ROOT/interfaces/tf2_msgs" -type f | sort | xargs cat | sha256sum | cut -c1-16)"
if [ ! -f "$TF2_STAMP" ]; then
  if "$VENV/bin/python" "$ROOT/scripts/build_interfaces.py" 2> >(grep -v "is ignored: it is neither a file nor a directory" >&2); then
    touch "$TF2_STAMP"
  else
    echo "warning: tf2_msgs was not built: no /tf or /tf_static on DDS (see scripts/build_interfaces.py)" >&2
  fi
fi
# The ROS wheels do not set AMENT_PREFIX_PATH; nothing here needs it, but ROS tools a user adds might.
export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:-$VENV}"
