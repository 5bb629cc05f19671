#!/usr/bin/env bash
# Builds the guidebot wheel, installs it with its test extras into a virtual environment (made
# on the first run, then reused) and runs the Python tests (tests/python). Needs Rust and
# Python >= 3.9 with venv (or virtualenv) and pip; the packages come from the package index.
# Environment:
#   PYTHON         the interpreter to build the environment from (default: python3)
#   GUIDEBOT_VENV  where to put it (default: <cargo target dir>/python-venv)
#   GUIDEBOT_CLI   the `guidebot` binary the log test runs (default: built here with cargo)
# Extra arguments go to pytest.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
venv="${GUIDEBOT_VENV:-$target/python-venv}"
python="${PYTHON:-python3}"

if [[ ! -x "$venv/bin/maturin" ]]; then
  rm -rf "$venv"
  "$python" -m venv "$venv" || "$python" -m virtualenv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet "maturin>=1.9.4,<2"
fi

dist="$target/python-dist"
rm -rf "$dist"
"$venv/bin/maturin" build --release --manifest-path "$root/crates/guidebot-py/Cargo.toml" --out "$dist"
wheels=("$dist"/guidebot-*.whl)
"$venv/bin/python" -m pip install --quiet "${wheels[0]}[test]"
# The same version may already be installed from an earlier build: replace it.
"$venv/bin/python" -m pip install --quiet --force-reinstall --no-deps "${wheels[0]}"

if [[ -z "${GUIDEBOT_CLI:-}" ]]; then
  cargo build --release --manifest-path "$root/Cargo.toml" -p guidebot-cli
  export GUIDEBOT_CLI="$target/release/guidebot"
fi

cd "$root"
"$venv/bin/python" -m pytest tests/python "$@"
