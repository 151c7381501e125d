#!/usr/bin/env bash
# Regenerates python/cmaplan/_core.pyi from the built module (needs pybind11-stubgen in .venv).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="$(mktemp -d)"
.venv/bin/pybind11-stubgen cmaplan._core -o "$out" --numpy-array-use-type-var --ignore-all-errors > /dev/null
cp "$out/cmaplan/_core.pyi" python/cmaplan/_core.pyi
touch python/cmaplan/py.typed
rm -rf "$out"
echo "wrote python/cmaplan/_core.pyi"
