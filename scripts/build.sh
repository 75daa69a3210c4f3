#!/usr/bin/env bash
# Configures and builds the default (Release, portable: no -march=native) preset into build/default.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset default >/dev/null
cmake --build --preset default
