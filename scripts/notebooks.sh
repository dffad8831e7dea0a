#!/usr/bin/env bash
# Execute every notebook in notebooks/ with the module of the build (default build/) and export
# it to notebooks-export/ as Markdown with PNG figures: `make notebooks`. Debian's python3
# (with python3-nbconvert, python3-ipykernel, python3-matplotlib) runs them.
set -euo pipefail
build="${1:-build}"
root="$(cd "$(dirname "$0")/.." && pwd)"
export PYTHONPATH="$(cd "$build" && pwd)/python"
export PYTHONHASHSEED=0 PYDEVD_DISABLE_FILE_VALIDATION=1
# A fixed matplotlib cache and no user configuration: the same figures on every machine.
export MPLCONFIGDIR="$(mktemp -d)"
trap 'rm -rf "$MPLCONFIGDIR"' EXIT
cd "$root"
for nb in notebooks/*.ipynb; do
  name="$(basename "$nb" .ipynb)"
  rm -rf "notebooks-export/${name}.md" "notebooks-export/${name}_files"
  /usr/bin/python3 -m nbconvert --to markdown --execute --ExecutePreprocessor.timeout=1200 \
    --ExecutePreprocessor.kernel_name=python3 --output-dir notebooks-export "$nb"
done
