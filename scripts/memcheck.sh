#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# valgrind memcheck on a representative subset of dlm: the fault and stepping tests (every
# error path of the table "Bad input and faults", the ERKStep and CVODE drivers, dense and
# sparse back ends) and a few `dlm run` commands, each under
#   valgrind --error-exitcode=1 --leak-check=full
# Usage: scripts/memcheck.sh [BUILD_DIR]   (default build; a Release build of the tests and dlm).
# Fails on the first invalid access, use of uninitialised memory or definite/possible leak.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
out=$(mktemp -d /tmp/dlm-memcheck-XXXXXX)
trap 'rm -rf "$out"' EXIT
vg=(valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,possible
    --show-leak-kinds=definite,possible --track-origins=no --quiet)

check() {
  local name="$1"; shift
  local start=$SECONDS
  if ! "${vg[@]}" --log-file="$out/$name.log" "$@" >"$out/$name.out" 2>&1; then
    echo "!! memcheck: $name failed: $*"
    cat "$out/$name.log"
    tail -20 "$out/$name.out"
    exit 1
  fi
  echo "   $name clean ($((SECONDS - start)) s)"
}

echo "== valgrind memcheck ($build)"
check fault_test "$build/tests/fault_test"
check step_hook_test "$build/tests/step_hook_test"
check mechanical_rhs_test "$build/tests/mechanical_rhs_test"
check sparse_mechanical_rhs_test "$build/tests/sparse_mechanical_rhs_test"
check spd_solver_test "$build/tests/spd_solver_test" --gtest_filter='*RefusesAZeroRow*:*RefusesIndefinite*:*RejectsMisuse*:*EmptyMatrix*'
check run_pendulum "$build/dlm" run --step 0.01 --t-end 2 --stats
check run_adaptive "$build/dlm" run --method merson --rtol 1e-8 --atol 1e-10 --t-end 2 --x0 2,0
check run_cvode "$build/dlm" run --method cvode-adams --rtol 1e-6 --atol 1e-8 --t-end 1
check run_chain_klu "$build/dlm" run --problem chain --param links=200 --method rk4 \
  --step 0.005 --t-end 0.5 --linear-solver klu --csv "$out/chain.csv"
check run_ida "$build/dlm" run --problem andrews --solver ida-ggl --rtol 1e-6 --atol 1e-8 \
  --t-end 0.003
# A failed run (singular C M⁻¹ Cᵀ) must release everything too; its exit status 1 is expected
# (valgrind's own error status is 99).
status=0
valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,possible \
  --quiet --log-file="$out/failed_run.log" "$build/dlm" run --step 0.01 --t-end 1 --x0 0,0 \
  >/dev/null 2>&1 || status=$?
if [ "$status" -ne 1 ]; then
  echo "!! memcheck: the failed run exited $status (expected 1)"; cat "$out/failed_run.log"; exit 1
fi
echo "   failed_run clean"
echo "== memcheck: all clean"
