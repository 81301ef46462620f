#!/usr/bin/env bash
# Installs what triax needs to build and test, from Debian's packages (the npm packages of
# the browser test are installed by scripts/test.sh).
set -euo pipefail
packages=(cmake g++ make libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libfmt-dev
          libfast-float-dev libgtest-dev libbenchmark-dev libbz2-dev liblz4-dev libzstd-dev libsqlite3-dev libyaml-cpp-dev pkg-config
          python3-dev pybind11-dev python3-numpy python3-pytest chromium
          python3-pandas python3-dask python3-distributed python3-venv python3-pip python3-setuptools python3-wheel
          clang-16 libfuzzer-16-dev libclang-rt-16-dev)
# Node.js and npm vendor the report's plotting library and run the browser test; the
# machine's own are used when there (a Debian nodejs/npm otherwise).
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
