#!/usr/bin/env bash
# Installs what lumped needs on Debian 12 (as root), skipping what is already there.
# Extra package names may be given as arguments (the demo adds gnuplot-nox for its plots).
set -euo pipefail
packages=(cmake make g++ gcc pkg-config libeigen3-dev libcmocka-dev "$@")
missing=()
for package in "${packages[@]}"; do
  dpkg -s "$package" >/dev/null 2>&1 || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "missing Debian packages: ${missing[*]} (run this as root, or apt-get install them)" >&2
    exit 1
  fi
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
