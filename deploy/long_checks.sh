#!/usr/bin/env bash
# The long checks, separate from the test command (hours, not minutes), each bounded:
#   deploy/long_checks.sh kill     kill -9 at 100 seeded moments of a campaign (CONELAB_KILL_POINTS)
#   deploy/long_checks.sh fuzz     every libFuzzer target for 10 M executions (CONELAB_FUZZ_RUNS)
#   deploy/long_checks.sh load     64 clients x 60 s against a realtime campaign (--clients/--seconds)
#   deploy/long_checks.sh all      the three, in that order
# Everything runs on loopback, with the loopback DDS configuration. Builds into ./build first.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-}"
case "$what" in
  kill|fuzz|load|all) ;;
  *) echo "usage: deploy/long_checks.sh kill|fuzz|load|all" >&2; exit 2 ;;
esac
deploy/setup.sh
build="${CONELAB_BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$(nproc)"
export CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds-loopback.xml"
export CONELAB_BIN="$PWD/$build/clients/cpp/conelab" CONELAB_RIGD="$PWD/$build/server/conelab-rigd"
export CONELAB_PYTHONPATH="$PWD/$build/python"

if [ "$what" = kill ] || [ "$what" = all ]; then
  echo "== kill -9 at ${CONELAB_KILL_POINTS:-100} moments"
  (cd tests/integration && CONELAB_KILL_POINTS="${CONELAB_KILL_POINTS:-100}" CONELAB_DDS_DOMAIN=71 \
    /usr/bin/python3 -m unittest -v test_server.ServerTest.test_kill_9_at_seeded_moments_loses_nothing)
fi
if [ "$what" = fuzz ] || [ "$what" = all ]; then
  echo "== fuzzing, ${CONELAB_FUZZ_RUNS:-10000000} executions per target"
  CONELAB_FUZZ_RUNS="${CONELAB_FUZZ_RUNS:-10000000}" CONELAB_FUZZ_SECONDS="${CONELAB_FUZZ_SECONDS:-36000}" \
    CONELAB_FUZZ_TIMEOUT="${CONELAB_FUZZ_TIMEOUT:-120}" deploy/fuzz.sh
  grep -h "stat::number_of_executed_units\|Done [0-9]* runs" \
    "${CONELAB_FUZZ_BUILD_DIR:-build-fuzz}/Testing/Temporary/LastTest.log" || true
fi
if [ "$what" = load ] || [ "$what" = all ]; then
  echo "== load: ${CONELAB_LOAD_CLIENTS:-64} clients x ${CONELAB_LOAD_SECONDS:-60} s"
  CONELAB_DDS_DOMAIN=72 /usr/bin/python3 tests/load/load_test.py \
    --clients "${CONELAB_LOAD_CLIENTS:-64}" --seconds "${CONELAB_LOAD_SECONDS:-60}" \
    --max-submissions "${CONELAB_LOAD_SUBMISSIONS:-2000}"
fi
