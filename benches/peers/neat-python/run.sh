#!/usr/bin/env bash
# neat-python's side of `ctf bench --peers`: a virtual environment with neat-python 2.0.0 (made on
# first use, in NEAT_VENV or the temp folder), then time_nets.py with any arguments given here.
set -euo pipefail
version=2.0.0
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="${NEAT_VENV:-${TMPDIR:-/tmp}/ctf-evo-neat-python-$version}"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c "import importlib.metadata as m, sys; sys.exit(m.version('neat-python') != '$version')" 2>/dev/null \
  || "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "neat-python==$version"
exec "$venv/bin/python" "$here/time_nets.py" "$@"
