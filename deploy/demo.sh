#!/usr/bin/env bash
# The demo: the paper's experiment on the digital twin, through the `conelab` CLI.
#   deploy/demo.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
conelab="${1:-build}/clients/cpp/conelab"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

echo "== Capability envelope of the built-in hexapod (classical cone, apex 0.1 m above the plate) =="
printf '%8s  %14s  %s\n' "f [Hz]" "max cone [deg]" "binding limit"
for f in 0.1 1 2 3 4; do
  "$conelab" kinematics envelope --motion classical --freq "$f" --pivot 0,0,0.1 --json |
    /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print("%8s  %14.3f  %s" % (sys.argv[1], d["max_cone_angle_deg"], d["limiting"]))' "$f"
done
echo
echo "== One test point: a 4 deg classical cone at 4 Hz, bw-vg500 device =="
"$conelab" simulate --motion classical --cone-angle 4 --freq 4 --periods 40 --device bw-vg500
echo
echo "== The paper's campaign: paper-classical (40 frequencies x 5 replicates) and the turntable comparison =="
time "$conelab" sweep --preset paper-classical --json > "$out/sweep.json"
"$conelab" compare --freqs 0.1,0.6,1,1.6,2,2.6,3,3.6,4 --json > "$out/compare.json"
/usr/bin/python3 deploy/paper_report.py "$out/sweep.json" "$out/compare.json"
