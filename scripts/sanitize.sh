#!/usr/bin/env bash
# The library and the CLI built with AddressSanitizer and UndefinedBehaviorSanitizer in
# ./build-sanitize (the fits with ASan alone: see src/CMakeLists.txt; the tests' own sources
# with ASan alone: tests/CMakeLists.txt), and the unit and CLI tests run there (any
# report fails the run).
# The browser tests (browser_*) and the Python tests stay in the normal build.
set -euo pipefail
cd "$(dirname "$0")/.."
# -O1 with line tables (the Debug type, its flags replaced): fast to build, Ceres' automatic
# derivatives being most of it, and the reports name the file and line.
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" -DTRIAX_WERROR=ON \
  -DTRIAX_BUILD_TESTS=ON -DTRIAX_UNITY_BUILD=ON \
  -DTRIAX_BUILD_BENCHMARKS=OFF -DTRIAX_PYTHON=OFF -DTRIAX_FITS_WITHOUT_UBSAN=ON -DTRIAX_TESTS_LIGHTLY_SANITIZED=ON \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-sanitize -j2 --target triax_tests triax_cli
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left out besides: the statistical tests that repeat one calibration over many seeds (their
# single-seed siblings run the same code here); under the sanitizers they took 320 s of 425.
statistical="ImuCalibration.StandardErrorsAreHonest|ImuCalibration.ErrorsCoverPoseErrorsTheModelLacks"
statistical+="|NoiseFit.RecoveredCoefficientsLieInTheirOwnIntervals|NoiseFit.WhiteNoiseHoldsBeyondTheSensorsFilter"
statistical+="|MagCalibrator.FullSphereNoWorseThanLi|ThermalFit.StandardErrorsAreHonest|ThermalFit.ALineIsSeldomMistakenForMore"
statistical+="|MagDetermination.ATumbleOverEveryOrientationBecomesDetermined"
statistical+="|ImuCalibration.SeparateFilesAtTheirOwnRatesKeepHonestErrors|ImuCalibration.RevolutionsOfAKnownAngleKeepHonestErrors"
ctest --test-dir build-sanitize --output-on-failure -j2 -E "browser_|python_tests|$statistical"
