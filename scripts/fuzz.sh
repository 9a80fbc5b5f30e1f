#!/usr/bin/env bash
# Builds the libFuzzer targets of the readers of untrusted input (tests/fuzz) with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer into ./build-fuzz (or $LVST_FUZZ_BUILD_DIR)
# and runs each for a bounded time, starting from seeds made by the project's writers plus the
# saved crash inputs of tests/fuzz/regressions/<target>/.
# Usage: scripts/fuzz.sh [SECONDS [TARGET...]]    SECONDS per target (default 20); targets:
#        material_pack material_folder btf_manifest ubo2014 obj ktx2 (default all)
# A crash, sanitizer report, leak, broken contract or input slower than 10 s fails the run and
# leaves the input in $BUILD_DIR/fuzz-artifacts/<target>/; once fixed, it belongs in
# tests/fuzz/regressions/<target>/, which the normal ctest suite replays. The corpus grows in
# $BUILD_DIR/fuzz-corpus/<target>/ from run to run.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

BUILD_DIR="${LVST_FUZZ_BUILD_DIR:-build-fuzz}"
SECONDS_EACH="${1:-20}"
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(material_pack material_folder btf_manifest ubo2014 obj ktx2)

if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found (scripts/setup.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi

# Only the libraries the targets reach (runtime, io, btf, for obj the GL part's OBJ reader,
# which calls no GL, and for ktx2 lvst::asset with its codecs) are built, instrumented for
# libFuzzer's coverage; no tests, no benchmarks. The GL part is configured because the OBJ
# reader and lvst::asset live in it; none of its GL code is built.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1" \
  -DLVST_SANITIZE=address,undefined -DLVST_BUILD_FUZZERS=ON -DLVST_BUILD_TESTS=OFF \
  -DLVST_BUILD_BENCH=OFF -DLVST_BUILD_GL=ON -DLVST_INSTALL=OFF >&2
build_targets=()
for t in "${TARGETS[@]}"; do build_targets+=("lvst_fuzz_$t" "lvst_fuzz_replay_$t"); done
cmake --build "$BUILD_DIR" -j"$(nproc)" --target "${build_targets[@]}" >&2
echo "fuzz: built $BUILD_DIR in $(( $(date +%s) - start )) s" >&2

export LVST_FUZZ_SCRATCH="$PWD/$BUILD_DIR/fuzz-scratch"
mkdir -p "$LVST_FUZZ_SCRATCH"
failed=()
for t in "${TARGETS[@]}"; do
  corpus="$BUILD_DIR/fuzz-corpus/$t"
  artifacts="$BUILD_DIR/fuzz-artifacts/$t"
  log="$BUILD_DIR/fuzz-$t.log"
  mkdir -p "$corpus" "$artifacts"
  "$BUILD_DIR/bin/lvst_fuzz_replay_$t" --write-seeds "$corpus" 2>/dev/null
  dirs=("$corpus")
  [ -d "tests/fuzz/regressions/$t" ] && dirs+=("tests/fuzz/regressions/$t")
  # New inputs go to the first folder only; the saved crash inputs are read, never changed.
  if "$BUILD_DIR/bin/lvst_fuzz_$t" -max_total_time="$SECONDS_EACH" -timeout=10 \
       -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" "${dirs[@]}" \
       >"$log" 2>&1; then
    echo "fuzz: $t: $(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1)" >&2
  else
    tail -n 60 "$log" >&2
    echo "fuzz: $t FAILED; the input is in $artifacts/, the log in $log" >&2
    failed+=("$t")
  fi
done
echo "fuzz: ${#TARGETS[@]} targets, ${SECONDS_EACH} s each; took $(( $(date +%s) - start )) s" >&2
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
