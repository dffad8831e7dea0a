#!/usr/bin/env bash
# Install workspan's build and test dependencies from Debian 12 packages.
# Idempotent: does nothing (and touches no network) when everything is present.
#   scripts/install-deps.sh          build + test dependencies (with the Python module's)
#   scripts/install-deps.sh --bench  also the benchmark peers (scipy, Open3D, OpenBLAS)
#   scripts/install-deps.sh --notebooks  also Jupyter's nbconvert and kernel, matplotlib
#   scripts/install-deps.sh --fuzz   also clang-14 with libFuzzer and its sanitizer runtimes
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev libhwy-dev libopenblas-dev libcgal-dev libgmp-dev libmpfr-dev
  libsuitesparse-dev libpcl-dev libqhull-dev
  # assimp: only the tests' exporters (tests/io/test_mesh_check.cpp); no reader uses it
  libassimp-dev
  catch2 libcli11-dev nlohmann-json3-dev libfmt-dev
  # the Python module (python/) and its tests: pytest, scipy as the reference of the fit
  python3-dev pybind11-dev python3-numpy python3-pytest python3-scipy
  # VTK's PLY reader (ParaView's), which the tests read the line sets' tubes with
  python3-vtk9
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(python3-open3d libopenblas0-pthread)
fi
if [[ "${1:-}" == "--fuzz" ]]; then
  packages+=(clang-14 libclang-rt-14-dev)
fi
if [[ "${1:-}" == "--notebooks" ]]; then
  packages+=(python3-nbconvert python3-ipykernel python3-matplotlib)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
