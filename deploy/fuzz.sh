#!/usr/bin/env bash
# The libFuzzer targets (tests/fuzz), built with clang into build-fuzz and run by CTest:
#   deploy/fuzz.sh            each target for CONELAB_FUZZ_SECONDS (default 10) seconds
#   CONELAB_FUZZ_SECONDS=600 deploy/fuzz.sh    a longer campaign
#   CONELAB_FUZZ_RUNS=10000000 CONELAB_FUZZ_SECONDS=36000 deploy/fuzz.sh   10 M executions each
#                             (deploy/long_checks.sh; the final stats print each target's count)
# New inputs the fuzzer finds go to build-fuzz/tests/fuzz/corpus-<target>; a crash leaves its
# input as crash-* in the working directory and fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
dir="${CONELAB_FUZZ_BUILD_DIR:-build-fuzz}"
seconds="${CONELAB_FUZZ_SECONDS:-10}"
runs="${CONELAB_FUZZ_RUNS:--1}"
timeout="${CONELAB_FUZZ_TIMEOUT:-10}"
CC=clang-14 CXX=clang++-14 cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCONELAB_FUZZ=ON -DCONELAB_FUZZ_SECONDS="$seconds" -DCONELAB_FUZZ_RUNS="$runs" \
  -DCONELAB_FUZZ_TIMEOUT="$timeout" >/dev/null
cmake --build "$dir" -j "$(nproc)" --target campaign_json campaign_proto config_json trace_blob bwvg_stream
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
