#!/usr/bin/env bash
# One-step set-up on a fresh Debian 12 machine (root): installs the Debian packages that are
# missing, configures and builds in Release, then
#   scripts/setup.sh run    runs the main job on the embedded default case (out/demo)
#   scripts/setup.sh test   runs the test suite through CTest (slow-labelled tests excluded;
#                           TRENCH_TEST_LABELS=slow scripts/setup.sh test runs those)
#   scripts/setup.sh build  only builds
set -euo pipefail
mode="${1:-run}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TRENCH_BUILD_DIR:-$root/build}"
jobs="${TRENCH_JOBS:-$(nproc)}"

packages=(build-essential cmake ninja-build pkg-config
          libbullet-dev libeigen3-dev libassimp-dev libcgal-dev libvtk9-dev catch2
          libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libboost-math-dev libnlopt-cxx-dev
          libopenmpi-dev openmpi-bin
          xvfb xauth fonts-dejavu-core)
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; else sudo=; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs"

case "$mode" in
  build) ;;
  run)
    shift || true
    "$build/trench-simulation" run --out "${TRENCH_OUT:-$root/out/demo}" "$@"
    ;;
  test)
    cd "$build"
    labels="${TRENCH_TEST_LABELS:-}"
    if [ -n "$labels" ]; then sel=(-L "$labels"); else sel=(-LE slow); fi
    # viz tests render offscreen through an X server: xvfb-run provides one on headless machines
    xvfb-run -a -s "-screen 0 1920x1080x24" ctest --output-on-failure "${sel[@]}" -j "$jobs" --timeout 900
    ;;
  *) echo "usage: scripts/setup.sh [run|test|build]" >&2; exit 2 ;;
esac
