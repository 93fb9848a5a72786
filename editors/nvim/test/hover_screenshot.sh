#!/usr/bin/env bash
# Makes docs/editor_hover.png: Neovim (this plugin) in a tmux pane on an example, `K` on a task
# name, the pane captured with its colours (`tmux capture-pane -e -p`) and drawn into a PNG by
# ansi_png.py (Pillow, installed into a throwaway virtualenv from PyPI).
#
#   editors/nvim/test/hover_screenshot.sh [TASKC] [OUT.png]
#
# TASKC is the taskc with `lsp` (default target/debug/taskc); OUT defaults to
# docs/editor_hover.png. Needs nvim, tmux, python3 and DejaVu Sans Mono (fonts-dejavu-core).
set -euo pipefail
repo="$(cd "$(dirname "$0")/../../.." && pwd)"
taskc="$(realpath "${1:-$repo/target/debug/taskc}")"
out="$(realpath -m "${2:-$repo/docs/editor_hover.png}")"
file="$repo/examples/table_3_5.task"
# The task whose name is hovered: `wipe` in the priority line.
line="$(grep -n '^priority press > wipe > rest' "$file" | cut -d: -f1)"
session="taskc-hover-$$"
work="$(mktemp -d)"
trap 'tmux kill-session -t "$session" 2>/dev/null || true; rm -rf "$work"' EXIT

"$taskc" lsp --help >/dev/null
venv="${TASKC_SHOT_VENV:-${TMPDIR:-/tmp}/taskc-shot-venv}"
if ! "$venv/bin/python" -c 'import PIL' 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet pillow
fi

tmux -f /dev/null new-session -d -s "$session" -x 112 -y 30 \
  "cd '$repo' && TASKC_BIN='$taskc' TERM=tmux-256color nvim --clean -u editors/nvim/test/hover_init.lua +$line '$file'"
# Wait for the server to attach (the status line says so), then hover `wipe`.
for _ in $(seq 100); do
  tmux capture-pane -t "$session" -p | grep -q 'taskc lsp: attached' && break
  sleep 0.1
done
tmux send-keys -t "$session" '0' 'fw'
sleep 0.5
tmux send-keys -t "$session" 'K'
sleep 1.5
tmux capture-pane -t "$session" -e -p > "$work/pane.ansi"
"$venv/bin/python" "$repo/editors/nvim/test/ansi_png.py" "$work/pane.ansi" "$out"
echo "wrote $out"
