#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Fuzzes dlm's command line and its --param parsing with libFuzzer (Debian's clang 14 and
# libclang-rt-14-dev), built with AddressSanitizer and UndefinedBehaviorSanitizer in
# build-fuzz/:
#   scripts/fuzz.sh [SECONDS]   runs each target for SECONDS (default 60); a crash, a sanitizer
#                               report, an uncaught exception or an input slower than 10 s (a
#                               hang) fails the script and leaves the input in build-fuzz/findings/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
jobs=$(nproc)

cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g1" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DDLM_SANITIZE=fuzzer-no-link,address,undefined -DDLM_BUILD_FUZZERS=ON \
  -DDLM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-fuzz -j"$jobs" --target cli_fuzz param_fuzz

mkdir -p build-fuzz/corpus/cli build-fuzz/corpus/param build-fuzz/findings
# Seeds: a few valid and invalid command lines (one argument per line) and --param texts.
printf 'run\n--step\n0.01\n--t-end\n0.05\n' >build-fuzz/corpus/cli/seed-run
printf 'run\n--method\nmerson\n--rtol\n1e-6\n--atol\n1e-8\n--t-end\n0.05\n--x0\n2,0\n' \
  >build-fuzz/corpus/cli/seed-adaptive
printf 'run\n--problem\nandrews\n--solver\nida-ggl\n--rtol\n1e-6\n--atol\n1e-8\n--t-end\n0.01\n' \
  >build-fuzz/corpus/cli/seed-ida
printf 'run\n--param\ng=1e3\n--formulation\nbaumgarte\n--alpha\n1\n--beta\n2\n--step\n0.01\n--t-end\n0.02\n' \
  >build-fuzz/corpus/cli/seed-param
printf 'bench\nsoak\n--cases\npendulum\n--samples\n3\n' >build-fuzz/corpus/cli/seed-soak
printf 'g=9.81' >build-fuzz/corpus/param/seed-g
printf 'l=-1e308' >build-fuzz/corpus/param/seed-l
printf 'm=0x1p-3' >build-fuzz/corpus/param/seed-hex

status=0
for target in cli param; do
  echo "== fuzzing ${target}_fuzz for ${seconds} s"
  dict=()
  [ "$target" = cli ] && dict=(-dict=fuzz/cli.dict)
  if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
      "build-fuzz/fuzz/${target}_fuzz" "${dict[@]}" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=512 -print_final_stats=1 \
      -artifact_prefix=build-fuzz/findings/"${target}"- \
      build-fuzz/corpus/"$target" 2>build-fuzz/"${target}".log; then
    echo "!! ${target}_fuzz found a problem; see build-fuzz/${target}.log and build-fuzz/findings/"
    tail -40 build-fuzz/"${target}".log
    status=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|cov: " build-fuzz/"${target}".log | tail -3
done
exit $status
