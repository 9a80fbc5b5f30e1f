#!/usr/bin/env bash
# Builds lvst with AddressSanitizer and UndefinedBehaviorSanitizer (GCC, plus the
# float-cast-overflow check that GCC leaves out of "undefined": a NaN or huge float turned into
# a texel index) into ./build-asan (or $LVST_SANITIZE_BUILD_DIR), and runs the fast tests of
# runtime/, fit/ and synth/ and the fuzz replays under it. The tests run the `lvst` of the same
# build, so the command line is checked too. Any report fails its test: the process halts with
# a non-zero status, leaks included (LeakSanitizer at exit).
# Usage: scripts/sanitize.sh    (after scripts/setup.sh has installed the packages)
#
# Left out, to keep the run near 15 minutes on 2 cores (build included):
#   - the end-to-end fits: the windowed captures against kNN and the layered against the
#     one-layer fit on the presets (minutes each under the sanitizers), and the cases that took
#     over 30 s here (fits of known materials through gen --from, the phase weight, the height
#     range of gen presets, eval --baselines, render-btf's border streaks and its output
#     safety). The code they run is the code the shorter fit and CLI cases run, on more data;
#   - the GL suite and the packaging and sample tests: GL is not built here (its drawing runs
#     inside Mesa, which is not instrumented, and slowest under ASan), and the packaging tests
#     configure and build projects of their own.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

BUILD_DIR="${LVST_SANITIZE_BUILD_DIR:-build-asan}"
# Test names (ctest -R/-E regexes) of the run.
INCLUDE='^(runtime|fit|synth|fuzz):'
EXCLUDE='capture is fitted|layered fit beats a one-layer fit|capture window.s fit has no clamped'
EXCLUDE+='|three lafortune layers are fitted back|gen --from renders of known materials are fitted'
EXCLUDE+='|phase weight recovers|estimates the height range of gen presets|eval --baselines prints'
EXCLUDE+='|render-btf never writes into its inputs|known fibre stack|known woven stack'

# Static constructors that read another file's globals before they are made are reported too.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:check_initialization_order=1"
ASAN_OPTIONS+=":strict_init_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

# -O2 as the release build (the fits would be too slow at -O0), line tables for the reports,
# and assertions on (no NDEBUG). Warnings are not errors here: under the sanitizers GCC 12
# reports -Wmaybe-uninitialized inside libstdc++'s std::function (through std::regex), which
# the normal build, warnings as errors, does not.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1" \
  -DLVST_SANITIZE=address,undefined,float-cast-overflow \
  -DLVST_BUILD_GL=OFF -DLVST_BUILD_BENCH=OFF -DLVST_WARNINGS_AS_ERRORS=OFF >&2
# Only what the run needs. Building the test executables lists their cases (a sanitized run
# of each), so the options above are already set.
cmake --build "$BUILD_DIR" -j"$(nproc)" --target \
  lvst lvst_tests_runtime lvst_tests_fit lvst_tests_synth \
  lvst_fuzz_replay_material_pack lvst_fuzz_replay_material_folder \
  lvst_fuzz_replay_btf_manifest lvst_fuzz_replay_ubo2014 >&2
echo "sanitize: built $BUILD_DIR in $(( $(date +%s) - start )) s" >&2

ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" -R "$INCLUDE" -E "$EXCLUDE"
echo "sanitize: build and tests took $(( $(date +%s) - start )) s" >&2
