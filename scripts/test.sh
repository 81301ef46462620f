#!/usr/bin/env bash
# Fresh machine to test results: install, build everything, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step's time, so that a slow run says where it went.
step() { echo "== test.sh: $1 (at ${SECONDS} s)"; }
step "installing"
bash scripts/install-deps.sh
# playwright-core for the browser test, as pinned in tests/browser/package-lock.json.
npm ci --prefix tests/browser --no-audit --no-fund --loglevel=error
step "the release build"
bash scripts/build.sh -DTRIAX_BUILD_TESTS=ON -DTRIAX_BUILD_BENCHMARKS=ON
# Hostile input stays fixed: the unit and CLI tests under ASan + UBSan (a build of their own
# and its tests, 14.5 of the whole run's 29 minutes on a 2-core machine, 2026-12-21; the
# release build before it 8.7), then each reader's libFuzzer harness on its seed corpus (3.7
# minutes with their build), then every test in the release build (1.8).
step "the sanitized build and its tests"
bash scripts/sanitize.sh
step "the fuzzers"
bash scripts/fuzz.sh
# Last, so that its summary closes the run.
step "every test"
ctest --test-dir build --output-on-failure -j2
