#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Fuzzing with libFuzzer: builds the targets of fuzz/ with clang-14 (AddressSanitizer,
# UndefinedBehaviorSanitizer, coverage) into build-fuzz/ and runs each for SECONDS (default 60)
# on its committed seed corpus fuzz/corpus/<target>/. Fails on the first finding (crash,
# sanitizer report, failed check, uncaught exception, an input slower than 10 s, more than 2 GB).
#   scripts/fuzz.sh [SECONDS]         every target
#   EHS_FUZZ_TARGETS="fuzz_override" scripts/fuzz.sh 600
# New interesting inputs go to build-fuzz/fuzz-corpus/<target>/, findings to
# build-fuzz/fuzz-findings/<target>/ (replay: build-fuzz/bin/<target> FILE); the last lines of
# each log are printed, among them libFuzzer's "#N DONE cov: ..." line. README: "Fuzzing".
set -euo pipefail
cd "$(dirname "$0")/.."
# What it needs, installed if missing (idempotent): Debian's clang-14 and its fuzzer/sanitizer runtime.
need=()
for p in clang-14 libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "fuzz: installing ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
secs="${1:-60}"
# A fixed seed (EHS_FUZZ_SEED, default 1) makes a CI run replayable; a long session can vary it.
seed="${EHS_FUZZ_SEED:-1}"
build="${EHS_FUZZ_BUILD_DIR:-build-fuzz}"
targets="${EHS_FUZZ_TARGETS:-fuzz_scenario fuzz_rt_samples fuzz_override fuzz_config}"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# -O1 with line tables only: sanitizer builds of the Eigen-heavy setup code compile much faster
# than at -O2 -g, and stack traces still name file and line.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DEHS_BUILD_FUZZERS=ON -DEHS_BUILD_TESTS=OFF \
  -DEHS_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j"$(nproc)" --target $targets

declare -A max_len=([fuzz_scenario]=16384 [fuzz_rt_samples]=4096 [fuzz_override]=1024 [fuzz_config]=16384)
dict=()
failed=()
for t in $targets; do
  mkdir -p "$build/fuzz-corpus/$t" "$build/fuzz-findings/$t"
  dict=()
  [[ -f "fuzz/$t.dict" ]] && dict=(-dict="fuzz/$t.dict")
  log="$build/fuzz-$t.log"
  echo "fuzz: $t for ${secs} s (log: $log)"
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0 \
     UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     "$build/bin/$t" -seed="$seed" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len="${max_len[$t]:-4096}" \
       -print_final_stats=1 -artifact_prefix="$build/fuzz-findings/$t/" "${dict[@]}" \
       "$build/fuzz-corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1; then
    grep -E "^#[0-9]+[[:space:]]+DONE" "$log" | tail -1 | sed "s/^/fuzz: $t: /"
    grep -E "^stat::number_of_executed_units" "$log" | sed "s/^/fuzz: $t: /"
  else
    echo "fuzz: $t: FINDING (see $log and $build/fuzz-findings/$t/)"
    grep -E "ERROR|SUMMARY|fuzz check failed|runtime error|Test unit written" "$log" | head -20 | sed "s/^/  /"
    failed+=("$t")
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: findings in: ${failed[*]}"
  exit 1
fi
echo "fuzz: no findings"
