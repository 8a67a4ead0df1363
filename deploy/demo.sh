#!/usr/bin/env bash
# The main job: a rig server on loopback runs the paper's campaign on the digital twin.
#   deploy/demo.sh [BUILD_DIR]
# Starts conelab-rigd (127.0.0.1, a free port, DDS on loopback only), submits paper-classical and
# the turntable comparison with the CLI in fast pacing (add --pacing realtime for wall-clock
# speed), shows their progress, prints the results next to the paper's figures, and stops the
# server cleanly. The database stays in $CONELAB_DEMO_DIR (default BUILD_DIR/demo) for SQL.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
conelab="$build/clients/cpp/conelab"
rigd="$build/server/conelab-rigd"
data="${CONELAB_DEMO_DIR:-$build/demo}"
mkdir -p "$data"
out="$(mktemp -d)"

"$rigd" --plaintext --listen 127.0.0.1:0 --db "$data/conelab.db" --rig-id demo-rig --pacing fast \
  --dds-domain "${CONELAB_DDS_DOMAIN:-7}" > "$out/rigd.out" 2> "$data/rigd.log" &
rigd_pid=$!
cleanup() {
  kill -TERM "$rigd_pid" 2>/dev/null && wait "$rigd_pid" 2>/dev/null || true
  rm -rf "$out"
}
trap cleanup EXIT
for _ in $(seq 100); do
  grep -q '^listening on ' "$out/rigd.out" 2>/dev/null && break
  sleep 0.1
done
server=$(sed -n 's/^listening on //p' "$out/rigd.out")
[ -n "$server" ] || { echo "conelab-rigd did not start:"; cat "$data/rigd.log"; exit 1; }
echo "== conelab-rigd listening on $server (database $data/conelab.db)"
"$conelab" rig info --server "$server" | sed -n '1,4p'

echo
echo "== Submitting paper-classical (40 frequencies x 5 replicates) and the turntable swings"
start=$(date +%s%N)
cone=$("$conelab" campaign submit --preset paper-classical --pacing fast --server "$server")
table=$("$conelab" campaign submit --preset paper-turntable --freqs 0.1,0.6,1,1.6,2,2.6,3,3.6,4 \
  --pacing fast --server "$server")
echo "   $cone (paper-classical)"
echo "   $table (paper-turntable)"
"$conelab" campaign watch "$cone" --server "$server" --json > "$out/cone.json"
"$conelab" campaign watch "$table" --server "$server" --json > "$out/table.json"
end=$(date +%s%N)
echo
/usr/bin/python3 deploy/paper_report.py "$out/cone.json" "$out/table.json"
echo
echo "== Both campaigns done in $(( (end - start) / 1000000 )) ms wall time; stopping the server"
