#!/usr/bin/env bash
# One entry point for the README's quick start.
#   ./dev.sh run    set up .venv and run the main job on the bundled example
#   ./dev.sh test   set up everything the tests need and run the whole suite
set -euo pipefail
cd "$(dirname "$0")"
PY=${PYTHON:-python3}

setup_python() {
  if [ ! -x .venv/bin/python ]; then "$PY" -m venv .venv; fi
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e ".[test]"
}

case "${1:-}" in
  run)
    setup_python
    .venv/bin/gddl check examples/spray_bottle
    ;;
  test)
    setup_python
    .venv/bin/python -m pytest -q
    ;;
  *)
    echo "usage: ./dev.sh run|test" >&2; exit 2 ;;
esac
