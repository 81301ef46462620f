#!/usr/bin/env bash
# Configures and builds triax in ./build (Release, warnings as errors, both cores).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTRIAX_WERROR=ON "$@"
cmake --build build -j2
