#!/usr/bin/env bash
# Run by install_test.sh inside its own mount namespace: sets up the scratch root and runs
# installed_checks.sh in it (chroot). Everything mounted here goes with the namespace.
set -euo pipefail
packages="$1" scratch="$2" domain="$3"
here="$(cd "$(dirname "$0")" && pwd)"

mount -t tmpfs tmpfs "$scratch"
mkdir -p "$scratch/upper" "$scratch/work" "$scratch/root"
mount -t overlay overlay -o "lowerdir=/,upperdir=$scratch/upper,workdir=$scratch/work" "$scratch/root"
root="$scratch/root"
mount --bind /proc "$root/proc"
mount --bind /dev "$root/dev"
mount -t tmpfs tmpfs "$root/tmp"
mount -t tmpfs tmpfs "$root/run"
mkdir -p "$root/tmp/packages"
cp "$packages"/*.deb "$root/tmp/packages/"
cp "$here/installed_checks.sh" "$root/tmp/"
# A clean environment: nothing of the build tree may leak in.
exec chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
  bash /tmp/installed_checks.sh /tmp/packages "$domain"
