#!/usr/bin/env bash
# Builds the VS Code extension: installs the locked dependencies from the npm registry and packs
# editors/vscode/taskc-task.vsix (install it with `code --install-extension taskc-task.vsix`).
# Needs Node 20 or newer and npm; about 20 s with a warm npm cache.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund --loglevel=error
node --test test/
npx --no-install vsce package --allow-missing-repository --skip-license --out taskc-task.vsix
