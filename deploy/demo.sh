#!/usr/bin/env bash
# The demo: what conelab computes today, through the `conelab` CLI.
#   deploy/demo.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
conelab="${1:-build}/clients/cpp/conelab"

echo "== The platform (built-in laboratory hexapod) =="
"$conelab" kinematics geometry
echo
echo "== Capability envelope of the classical cone (pivot 0.1 m above the top plate) =="
printf '%8s  %14s  %s\n' "f [Hz]" "max cone [deg]" "binding limit"
for f in 0.1 0.6 1 1.6 2 2.6 3 3.6 4; do
  json=$("$conelab" kinematics envelope --motion classical --freq "$f" --pivot 0,0,0.1 --json)
  /usr/bin/python3 -c 'import json,sys; d=json.loads(sys.argv[2]); print("%8s  %14.3f  %s" % (sys.argv[1], d["max_cone_angle_deg"], d["limiting"]))' "$f" "$json"
done
echo
echo "== A 10 deg classical cone at 1 Hz: roll and pitch 90 deg apart, tilt constant =="
printf '%6s  %10s  %10s  %10s\n' "t [s]" "roll [deg]" "pitch [deg]" "tilt [deg]"
for t in 0 0.125 0.25 0.375 0.5; do
  json=$("$conelab" motion sample --motion classical --cone-angle 10 --freq 1 --t "$t" --json)
  /usr/bin/python3 -c 'import json,sys; d=json.loads(sys.argv[2]); print("%6s  %10.4f  %10.4f  %10.4f" % (sys.argv[1], d["roll_deg"], d["pitch_deg"], d["tilt_deg"]))' "$t" "$json"
done
echo
echo "== Inverse then forward kinematics of a tilted pose =="
legs=$("$conelab" kinematics ik --pose 0.01,-0.02,0.62,5,-3,2 --json |
  /usr/bin/python3 -c 'import json,sys; print(",".join(repr(x) for x in json.load(sys.stdin)["legs_m"]))')
echo "legs [m]: $legs"
"$conelab" kinematics fk --legs "$legs"
