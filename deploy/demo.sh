#!/usr/bin/env bash
# The main job: a small lab on loopback runs the paper's campaign on digital twins.
#   deploy/demo.sh [BUILD_DIR]
# Starts three conelab-rigd (127.0.0.1, free ports, DDS on loopback only): two Stewart twins of
# different geometry (the default hexapod and a compact one, hexapod only, tagged `stewart`) and
# a turntable twin (no hexapod, tagged `turntable`) for the comparison swings, and conelab-labd
# over them. Submits paper-classical sharded over the Stewart rigs and
# the turntable comparison with the `conelab lab` CLI in fast pacing, shows their progress, prints
# the results next to the paper's figures, and stops everything cleanly. The databases stay in
# $CONELAB_DEMO_DIR (default BUILD_DIR/demo) for SQL: lab.db has the lab's `point_results`.
# The cone campaign's calibration report goes there too (report-ID.html).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
conelab="$build/clients/cpp/conelab"
rigd="$build/server/conelab-rigd"
labd="$build/lab/conelab-labd"
data="${CONELAB_DEMO_DIR:-$build/demo}"
domain="${CONELAB_DDS_DOMAIN:-7}"
mkdir -p "$data"
rm -f "$data"/*.db "$data"/*.db-wal "$data"/*.db-shm
out="$(mktemp -d)"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$out"
}
trap cleanup EXIT

# Starts a server in the background; its "listening on ADDR" address in $out/NAME.addr.
start() {
  local name=$1
  shift
  "$@" > "$out/$name.out" 2> "$data/$name.log" &
  pids+=($!)
  for _ in $(seq 300); do
    grep -q '^listening on ' "$out/$name.out" 2>/dev/null && break
    sleep 0.1
  done
  sed -n 's/^listening on //p' "$out/$name.out" > "$out/$name.addr"
  [ -s "$out/$name.addr" ] || { echo "$name did not start:"; cat "$data/$name.log"; exit 1; }
}

echo "== Starting three rig servers and the lab server (loopback, fast pacing)"
start hexapod-a "$rigd" --plaintext --listen 127.0.0.1:0 --db "$data/hexapod-a.db" \
  --rig-id hexapod-a --pacing fast --dds-domain "$domain" --stages hexapod
start hexapod-b "$rigd" --plaintext --listen 127.0.0.1:0 --db "$data/hexapod-b.db" \
  --rig-id hexapod-b --pacing fast --dds-domain "$domain" --geometry deploy/geometry-compact.json \
  --stages hexapod
start turntable "$rigd" --plaintext --listen 127.0.0.1:0 --db "$data/turntable.db" \
  --rig-id turntable --pacing fast --dds-domain "$domain" --stages turntable
cat > "$out/labd.json" <<EOF
{"plaintext": true, "poll_interval_s": 0.2, "rigs": [
  {"id": "hexapod-a", "endpoint": "$(cat "$out/hexapod-a.addr")", "tags": ["stewart"]},
  {"id": "hexapod-b", "endpoint": "$(cat "$out/hexapod-b.addr")", "tags": ["stewart"]},
  {"id": "turntable", "endpoint": "$(cat "$out/turntable.addr")", "tags": ["turntable"]}]}
EOF
start lab "$labd" --config "$out/labd.json" --listen 127.0.0.1:0 --db "$data/lab.db" --dds-domain "$domain"
lab=$(cat "$out/lab.addr")
for _ in $(seq 300); do
  [ "$("$conelab" lab rigs --server "$lab" --json | grep -o '"health":"good"' | wc -l)" = 3 ] && break
  sleep 0.1
done
"$conelab" lab rigs --server "$lab"

echo
echo "== Submitting paper-classical (40 frequencies x 5 replicates), sharded over the Stewart rigs,"
echo "   and the turntable swings"
start=$(date +%s%N)
cone=$("$conelab" lab submit --server "$lab" --preset paper-classical --tags stewart --shard \
  --pacing fast --json)
table=$("$conelab" lab submit --server "$lab" --preset paper-turntable --tags turntable \
  --freqs 0.1,0.6,1,1.6,2,2.6,3,3.6,4 --pacing fast --json)
cone_id=$(echo "$cone" | sed 's/.*"campaign_id":"\([^"]*\)".*/\1/')
table_id=$(echo "$table" | sed 's/.*"campaign_id":"\([^"]*\)".*/\1/')
echo "   $cone_id (paper-classical, admitted to: $(echo "$cone" | sed 's/.*"rigs":\[\([^]]*\)\].*/\1/'))"
echo "   $table_id (paper-turntable, admitted to: $(echo "$table" | sed 's/.*"rigs":\[\([^]]*\)\].*/\1/'))"
"$conelab" lab watch --server "$lab" "$cone_id" --json > "$out/cone.json"
"$conelab" lab watch --server "$lab" "$table_id" --json > "$out/table.json"
end=$(date +%s%N)
echo
/usr/bin/python3 deploy/paper_report.py "$out/cone.json" "$out/table.json"
echo
"$conelab" lab list --server "$lab"
echo
echo "== Calibration report of the cone campaign (HTML; conelab lab report ... --out FILE.pdf prints a PDF)"
rm -f "$data"/report-*.html
"$conelab" lab report "$cone_id" --server "$lab" --out "$data/report-$cone_id.html" \
  --lab-name "conelab demo lab" --customer "demo"
echo
echo "== Both campaigns done in $(( (end - start) / 1000000 )) ms wall time; stopping the lab"
