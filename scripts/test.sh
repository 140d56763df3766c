#!/usr/bin/env bash
# Sets up (packages + data), builds, and runs every test: unit, GL (headless,
# llvmpipe without a GPU) and install tests in a RelWithDebInfo build, then the
# unit tests again under AddressSanitizer + UndefinedBehaviorSanitizer, the
# loader thread's tests under ThreadSanitizer, and a short libFuzzer run of the
# package reader.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="$(nproc)"

bash scripts/setup.sh

echo "== release build"
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build/release -j "$jobs"
ctest --test-dir build/release -j "$jobs" --output-on-failure

echo "== sanitizer build (ASan + UBSan), unit tests"
cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DICTINUS_SANITIZE=ON \
  -DICTINUS_BUILD_SAMPLES=OFF -DICTINUS_BUILD_TOOLS=OFF -DICTINUS_BUILD_GL_TESTS=OFF
cmake --build build/asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/asan -L unit -j "$jobs" --output-on-failure

echo "== ThreadSanitizer build, the streaming loader thread"
cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DICTINUS_SANITIZE_THREAD=ON \
  -DICTINUS_BUILD_SAMPLES=OFF -DICTINUS_BUILD_TOOLS=OFF -DICTINUS_BUILD_GL_TESTS=OFF
cmake --build build/tsan -j "$jobs" --target test_streaming
TSAN_OPTIONS=halt_on_error=1 build/tsan/bin/test_streaming --gtest_filter='Loader*'

echo "== fuzzing the package reader (clang libFuzzer, 30 s)"
CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DICTINUS_BUILD_FUZZERS=ON \
  -DICTINUS_BUILD_TESTS=OFF -DICTINUS_BUILD_SAMPLES=OFF -DICTINUS_BUILD_TOOLS=OFF
cmake --build build/fuzz -j "$jobs" --target fuzz_package fuzz_package_seed
build/fuzz/bin/fuzz_package_seed build/fuzz/corpus
build/fuzz/bin/fuzz_package -max_total_time=30 -rss_limit_mb=2048 build/fuzz/corpus
