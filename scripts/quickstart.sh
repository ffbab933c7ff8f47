#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The quick start of dlm on Debian 12, as root:
#   scripts/quickstart.sh deps    installs what is missing and nothing else: the Debian packages,
#                                 and SUNDIALS 7.1.1 and 6.4.1 built with optimisation from Debian's
#                                 source packages into /opt/dlm/sundials-VERSION
#                                 (scripts/build_sundials.sh; a second run does nothing);
#   scripts/quickstart.sh paper   deps, a Release build, then the paper's experiments into
#                                 results/paper (CSV, PNG);
#   scripts/quickstart.sh test    deps, a Release build, then the whole test suite, the installed
#                                 package, the API reference, the suite again with AddressSanitizer
#                                 and UndefinedBehaviorSanitizer, valgrind memcheck on a subset, the
#                                 whole suite and the installed package again against the optimised
#                                 SUNDIALS 6.4.1 (the default build uses 7.1.1 when present), and the
#                                 library with its core tests against Debian's packaged SUNDIALS.
set -euo pipefail
cd "$(dirname "$0")/.."

mode="${1:-}"
case "$mode" in
  deps|paper|test) ;;
  *) echo "usage: $0 deps|paper|test" >&2; exit 2 ;;
esac

packages=(build-essential cmake pkg-config dpkg-dev
          libsundials-dev libeigen3-dev libsuitesparse-dev liblapack-dev
          libboost-math-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
          python3-matplotlib python3-numpy valgrind)
packages+=(doxygen)  # the API reference, target doc
packages+=(libopenmpi-dev openmpi-bin)  # dlm ensemble across processes (mpirun)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "== Debian packages: all there"
fi
# The optimised SUNDIALS that the default `cmake -S . -B build` finds (docs/sundials.md).
bash scripts/build_sundials.sh 7.1.1
bash scripts/build_sundials.sh 6.4.1
if [ "$mode" = deps ]; then exit 0; fi

jobs=$(nproc)
echo "== building (Release) in build/"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"

if [ "$mode" = paper ]; then
  echo "== dlm paper --out results/paper"
  build/dlm paper --out results/paper
  echo "== done: CSV and PNG files in results/paper/"
else
  echo "== ctest (Release)"
  ctest --test-dir build --output-on-failure -j"$jobs"
  echo "== installed package: examples/downstream built against a temporary prefix"
  bash scripts/check_package.sh build
  echo "== API reference (Doxygen; any warning fails)"
  cmake --build build --target doc
  echo "== building with AddressSanitizer and UndefinedBehaviorSanitizer in build-sanitize/"
  # Without Simbody even where it is installed: an uninstrumented library (docs/notes/simbody.md).
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
    -DDLM_SANITIZE=address,undefined -DDLM_BUILD_BENCHMARKS=OFF -DDLM_WITH_SIMBODY=OFF
  cmake --build build-sanitize -j"$jobs"
  echo "== ctest (sanitizers)"
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" --timeout 900
  bash scripts/memcheck.sh build
  # The other supported SUNDIALS major version (docs/install.md): the whole suite and the package.
  sundials64=/opt/dlm/sundials-6.4.1
  if grep -q "^DLM_SUNDIALS_PREFIX:PATH=$sundials64\$" build/CMakeCache.txt; then
    echo "== the default build already uses SUNDIALS 6.4.1: no second SUNDIALS to test"
  else
    echo "== the whole suite against the optimised SUNDIALS 6.4.1 in build-sundials-6.4.1/"
    cmake -S . -B build-sundials-6.4.1 -DCMAKE_BUILD_TYPE=Release -DDLM_SUNDIALS_PREFIX=$sundials64 \
      -DDLM_BUILD_BENCHMARKS=OFF
    cmake --build build-sundials-6.4.1 -j"$jobs"
    ctest --test-dir build-sundials-6.4.1 --output-on-failure -j"$jobs" --timeout 900
    bash scripts/check_package.sh build-sundials-6.4.1
  fi
  echo "== the library and its core tests against Debian's packaged SUNDIALS in build-debian-sundials/"
  cmake -S . -B build-debian-sundials -DCMAKE_BUILD_TYPE=Release -DDLM_SUNDIALS_PREFIX=/usr \
    -DDLM_BUILD_BENCHMARKS=OFF -DDLM_BUILD_COMPARISONS=OFF
  cmake --build build-debian-sundials -j"$jobs"
  ctest --test-dir build-debian-sundials --output-on-failure -j"$jobs" --timeout 900
fi
