#!/usr/bin/env bash
# Configures and builds triax in ./build (Release, warnings as errors, both cores; the commands,
# tests and Python module in batches, which a build from scratch wants: -DTRIAX_UNITY_BUILD=OFF
# after it for quicker rebuilds of one file).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTRIAX_WERROR=ON -DTRIAX_UNITY_BUILD=ON "$@"
cmake --build build -j2
