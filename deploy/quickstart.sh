#!/usr/bin/env bash
# The README's two commands:
#   deploy/quickstart.sh demo   set up, build, and run the demo
#   deploy/quickstart.sh test   set up, build, and run the whole test suite (what CI runs),
#                               then each libFuzzer target for 10 s (deploy/fuzz.sh)
# Builds into ./build (Ninja, Release); rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

mode="${1:-}"
case "$mode" in
  demo|test) ;;
  *) echo "usage: deploy/quickstart.sh demo|test" >&2; exit 2 ;;
esac

deploy/setup.sh

build_dir="${CONELAB_BUILD_DIR:-build}"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON   # warnings are errors in CI
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCONELAB_WERROR="$werror" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"

# Every DDS participant this project starts stays on loopback.
export CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds-loopback.xml"

if [ "$mode" = demo ]; then
  exec deploy/demo.sh "$build_dir"
fi
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
# The libFuzzer targets, a bounded run of each (clang build in build-fuzz).
exec deploy/fuzz.sh
