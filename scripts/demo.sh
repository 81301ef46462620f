#!/usr/bin/env bash
# Fresh machine to demo: install, build, calibrate a simulated worst-case recording.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DTRIAX_BUILD_TESTS=OFF -DTRIAX_BUILD_BENCHMARKS=OFF
./build/triax demo
