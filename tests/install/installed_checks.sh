#!/usr/bin/env bash
# Inside the scratch root (see install_test.sh): install, run and remove the packages.
set -euo pipefail
packages="$1" domain="$2"
fail() { echo "install test: FAIL: $*" >&2; exit 1; }
step() { echo "== $*"; }

step "dpkg -i (dependencies checked against this machine's packages)"
dpkg -i "$packages"/conelab-common_*.deb "$packages"/conelab-rigd_*.deb "$packages"/conelab-labd_*.deb \
  "$packages"/conelab_*.deb "$packages"/python3-conelab_*.deb
for p in conelab-common conelab-rigd conelab-labd conelab python3-conelab; do
  [ "$(dpkg-query -W -f='${Status}' "$p")" = "install ok installed" ] || fail "$p is not installed"
done

step "the programs from /usr/bin"
[ "$(command -v conelab)" = /usr/bin/conelab ] || fail "conelab is not /usr/bin/conelab"
version="$(dpkg-query -W -f='${Version}' conelab)"
for prog in conelab conelab-rigd conelab-labd; do
  out="$(/usr/bin/$prog --version)"
  [ "$out" = "$prog $version" ] || fail "$prog --version printed '$out', not '$prog $version'"
done

step "the system user, state directory and configs from the maintainer scripts"
getent passwd conelab >/dev/null || fail "no user conelab"
[ "$(getent passwd conelab | cut -d: -f7)" = /usr/sbin/nologin ] || fail "conelab has a login shell"
[ "$(stat -c '%U:%G %a' /var/lib/conelab)" = "conelab:conelab 750" ] || fail "/var/lib/conelab: $(stat -c '%U:%G %a' /var/lib/conelab)"
for f in rigd.json labd.json cyclonedds-lan.xml; do
  [ "$(stat -c '%U:%G %a' /etc/conelab/$f)" = "root:conelab 640" ] || fail "/etc/conelab/$f: $(stat -c '%U:%G %a' /etc/conelab/$f)"
done
dpkg-query --showformat='${Conffiles}\n' -W conelab-rigd | grep -q /etc/conelab/rigd.json || fail "rigd.json is not a conffile"

step "the systemd units: valid, Type=notify, exposure below 4"
for unit in conelab-rigd conelab-labd; do
  file=/usr/lib/systemd/system/$unit.service
  grep -q "^ExecStart=/usr/bin/$unit " "$file" || fail "$unit.service does not start /usr/bin/$unit"
  grep -q '^Type=notify$' "$file" || fail "$unit.service is not Type=notify"
  doc="$(sed -n 's|^Documentation=file://||p' "$file")"
  [ -f "$doc" ] || fail "$unit.service names documentation $doc that is not installed"
  systemd-analyze verify --man=no "$file" || fail "systemd-analyze verify $file"
  exposure="$(systemd-analyze security --offline=true --no-pager "$file" | sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p')"
  [ -n "$exposure" ] || fail "no exposure level for $unit"
  awk -v e="$exposure" 'BEGIN { exit !(e < 4.0) }' || fail "$unit exposure $exposure is not below 4"
  echo "$unit: exposure $exposure"
done

step "the installed rig server, as the conelab user, and the installed clients"
export CYCLONEDDS_URI=file:///usr/share/conelab/cyclonedds-loopback.xml
log=/tmp/rigd.log
setpriv --reuid=conelab --regid=conelab --init-groups env CYCLONEDDS_URI="$CYCLONEDDS_URI" /usr/bin/conelab-rigd --listen 127.0.0.1:0 \
  --db /var/lib/conelab/install-test.db --plaintext --pacing fast --dds-domain "$domain" \
  --rig-id rig-install-test >/tmp/rigd.out 2>"$log" &
rigd=$!
trap 'kill $rigd 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  grep -q '^listening on ' /tmp/rigd.out 2>/dev/null && break
  kill -0 $rigd 2>/dev/null || { cat "$log" >&2; fail "conelab-rigd exited"; }
  sleep 0.1
done
server="$(sed -n 's/^listening on //p' /tmp/rigd.out)"
[ -n "$server" ] || { cat "$log" >&2; fail "conelab-rigd did not listen"; }
export CONELAB_SERVER="$server"
[ "$(conelab rig info --json | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["rig_id"])')" = rig-install-test ] \
  || fail "conelab rig info does not name the rig"
id="$(conelab campaign submit --preset paper-classical --freqs 2 --replicates 1 --json \
      | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["campaign_id"])')"
conelab campaign wait "$id" >/dev/null || fail "campaign $id did not finish"
# The installed Python client reads the same result: the paper-classical preset's 2 Hz point.
/usr/bin/python3 - "$server" "$id" <<'PY' || fail "the installed Python client"
import sys
import conelab_client
from conelab_client import RigClient
assert conelab_client.__file__.startswith("/usr/lib/python3/dist-packages/"), conelab_client.__file__
rig = RigClient(sys.argv[1])
assert rig.get(sys.argv[2])["state"] == "finished"
points = rig.results(sys.argv[2])
assert len(points) == 1 and abs(points[0]["freq_hz"] - 2.0) < 1e-12, points
s = points[0]["axes"]["roll"]["sensitivity_db"]
assert -3.0 < s < 0.0, s   # a 3 Hz-bandwidth device attenuates a 2 Hz cone, by less than 3 dB
print("python3-conelab: campaign", sys.argv[2], "roll S %.3f dB" % s)
PY
[ "$(stat -c '%U' /var/lib/conelab/install-test.db)" = conelab ] || fail "the database is not the conelab user's"
grep -q "campaign $id finished" "$log" || { cat "$log" >&2; fail "the log has no line for the campaign's end"; }
kill -TERM $rigd
wait $rigd || fail "conelab-rigd did not stop cleanly"
trap - EXIT

step "remove, then purge"
dpkg -r conelab python3-conelab conelab-rigd conelab-labd
[ ! -e /usr/bin/conelab-rigd ] && [ ! -e /usr/bin/conelab ] || fail "programs left after dpkg -r"
[ ! -e /usr/lib/python3/dist-packages/conelab_client ] && [ ! -e /usr/lib/python3/dist-packages/conelab ] \
  || fail "python3-conelab left its directories behind (bytecode)"
[ -e /etc/conelab/rigd.json ] || fail "dpkg -r removed a conffile"
dpkg --purge conelab-rigd conelab-labd conelab-common
[ ! -e /etc/conelab/rigd.json ] || fail "purge left /etc/conelab/rigd.json"
[ -e /var/lib/conelab/install-test.db ] || fail "purge removed the results in /var/lib/conelab"
echo "install test: passed"
