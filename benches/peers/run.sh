#!/usr/bin/env bash
# The peer benchmark of issue 17: PlaCo (hard and weighted) and taskc on one problem, one run.
# Usage: benches/peers/run.sh            (from anywhere inside the repository)
# Environment: PEERS_VENV (default target/peers-venv), PEERS_PYTHON (default python3),
#              PEER_EPISODES (taskc's timed episodes, default 5).
# See benches/peers/README.md for what each time includes.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${PEERS_VENV:-$root/target/peers-venv}"
out="$root/target/peers/$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"

if [ ! -x "$venv/bin/python" ]; then
    "${PEERS_PYTHON:-python3}" -m venv "$venv"
    "$venv/bin/pip" install --quiet --upgrade pip
    "$venv/bin/pip" install --quiet -r "$here/requirements.txt"
fi

echo "== PlaCo ($("$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("placo"))'))"
# urdfdom prints warnings about the capsules it does not know; the copy it reads has none.
(cd "$here" && "$venv/bin/python" placo_peer.py "$out")

echo "== taskc (cargo bench -p taskc-runtime --bench peer)"
(cd "$root" && TASKC_PEER_OUT="$out" cargo bench --quiet -p taskc-runtime --bench peer)

echo "== comparison ($out)"
(cd "$here" && "$venv/bin/python" compare.py "$out")
