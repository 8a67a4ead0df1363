#!/usr/bin/env bash
# Installs the Debian 12 packages conelab needs — exactly these, and nothing when they are all
# present already. Idempotent; needs root (or sudo) only when something is missing.
set -euo pipefail

PACKAGES=(
  # build
  cmake ninja-build g++ pkg-config ccache
  # gRPC and Protobuf (C++ and the Python client)
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  python3 python3-grpcio python3-protobuf python3-matplotlib
  # math, DDS, storage
  libeigen3-dev cyclonedds-dev cyclonedds-tools libsqlite3-dev sqlite3 zlib1g-dev
  # the CLI's JSON output; the servers' log (spdlog, journald) and systemd readiness
  nlohmann-json3-dev libspdlog-dev libsystemd-dev
  # the Debian packages (cpack's dependency lists: dpkg-shlibdeps) and their install test
  # (systemd-analyze verify/security of the units, adduser in the maintainer scripts)
  dpkg-dev systemd adduser
  # the ROS 2 naming test's DDS of another vendor (eProsima Fast DDS and its type generator)
  libfastrtps-dev fastddsgen
  # TLS and token hashing (OpenSSL), test certificates (openssl)
  libssl-dev openssl
  # tests, fuzzing (clang's libFuzzer) and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev
  # the dashboard (HTTP) and its test in a real browser
  libcpp-httplib-dev chromium
  # calibration reports: the PDF check renders pages with pdftoppm, reads text with pdftotext
  poppler-utils
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node and npm (the browser test's driver from the npm registry): Debian's, unless a node is here.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "setup: missing packages (${missing[*]}) and not root; run this script as root" >&2
    exit 1
  fi
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
