#!/usr/bin/env bash
# The Debian packages as a lab installs them: `cpack -G DEB` output installed with dpkg into a
# scratch root (an overlay over this machine's /, in a mount namespace of its own: the machine
# itself is not changed), then the installed programs run from /usr/bin — the CLI, the rig
# server as the conelab user with the installed Cyclone loopback XML, a campaign submitted by the
# installed CLI and read by the installed Python client — and the packages removed and purged.
#
#   tests/install/install_test.sh PACKAGES_DIR [DDS_DOMAIN]
#
# Needs root (mount namespaces, dpkg); exits 77 (skipped) without it.
set -euo pipefail

packages="$(cd "$1" && pwd)"
domain="${2:-69}"
here="$(cd "$(dirname "$0")" && pwd)"
if [ "$(id -u)" -ne 0 ]; then
  echo "install test: needs root (a mount namespace and dpkg); skipped" >&2
  exit 77
fi
for p in conelab-common conelab-rigd conelab-labd conelab python3-conelab; do
  if ! ls "$packages/${p}"_*.deb >/dev/null 2>&1; then
    echo "install test: $packages has no ${p}_*.deb (run cpack -G DEB in the build directory)" >&2
    exit 1
  fi
done

scratch="$(mktemp -d /tmp/conelab-install.XXXXXX)"
trap 'rm -rf "$scratch"' EXIT
unshare --mount --propagation private bash "$here/in_scratch_root.sh" "$packages" "$scratch" "$domain"
