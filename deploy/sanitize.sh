#!/usr/bin/env bash
# The test suite under sanitizers (a long check, not part of the quick start):
#   deploy/sanitize.sh            AddressSanitizer + UndefinedBehaviorSanitizer, whole suite
#   deploy/sanitize.sh thread     ThreadSanitizer, the rig, campaign, store and server tests
#   deploy/sanitize.sh all        both, one after the other
# Builds into build-asan / build-tsan (RelWithDebInfo) and runs CTest there.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-address}"
if [ "$mode" = all ]; then
  "$0" address
  exec "$0" thread
fi
deploy/setup.sh
export CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds-loopback.xml"
case "$mode" in
  address)
    dir=build-asan
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCONELAB_SANITIZE=address,undefined -DCONELAB_BUILD_BENCHMARKS=OFF >/dev/null
    cmake --build "$dir" -j "$(nproc)"
    # Timing bounds mean nothing at a tenth of the speed: the load test checks correctness here.
    CONELAB_LOAD_SLIP_MS=1000 CONELAB_SANITIZER=address \
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
    ;;
  thread)
    dir=build-tsan
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCONELAB_SANITIZE=thread -DCONELAB_BUILD_BENCHMARKS=OFF >/dev/null
    cmake --build "$dir" -j "$(nproc)"
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/deploy/tsan.supp" \
      ctest --test-dir "$dir" --output-on-failure -R 'RunCampaign|SimulatedStewartRig|EventQueue|Authorizer|FaultVfs|CampaignStore|PlanCampaign|server_(integration|security|reliability|hostile)_test'
    ;;
  *) echo "usage: deploy/sanitize.sh [address|thread|all]" >&2; exit 2 ;;
esac
