#!/usr/bin/env bash
# Checks the installed package as a user gets it: installs the build in BUILD_DIR (default build)
# into a temporary prefix, checks that no installed file refers to the source or build tree and
# that no installed header includes Boost, then configures, builds and runs examples/downstream
# against that prefix ONLY (the CMake package registry is off and dlm exports nothing from its
# build tree). Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
build=$(cd "${1:-build}" && pwd)

work=$(mktemp -d /tmp/dlm-package-XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

echo "== cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log"

if grep -rlF -e "$src" -e "$build" "$prefix/lib/cmake/dlm" >/dev/null; then
  echo "check_package: the installed CMake files refer to the source or build tree:" >&2
  grep -rnF -e "$src" -e "$build" "$prefix/lib/cmake/dlm" >&2
  exit 1
fi
if grep -rlE '#[[:space:]]*include[[:space:]]*[<"]boost/' "$prefix/include" >/dev/null; then
  echo "check_package: installed headers include Boost, which the package does not bring:" >&2
  grep -rnE '#[[:space:]]*include[[:space:]]*[<"]boost/' "$prefix/include" >&2
  exit 1
fi

echo "== downstream example against $prefix"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$src/examples/downstream" -B "$work/downstream" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "${launcher[@]}" \
  >"$work/configure.log" || { cat "$work/configure.log" >&2; exit 1; }
found=$(sed -n 's/^dlm_DIR:PATH=//p' "$work/downstream/CMakeCache.txt")
if [ "$found" != "$prefix/lib/cmake/dlm" ]; then
  echo "check_package: find_package(dlm) found '$found', not the installed $prefix/lib/cmake/dlm" >&2
  exit 1
fi
cmake --build "$work/downstream" >"$work/build.log" || { cat "$work/build.log" >&2; exit 1; }
for program in pendulum plugins c_pendulum c_cvode_pendulum c_arkstep_pendulum c_chain_sparse; do
  "$work/downstream/${program}_downstream"
done
echo "== package check passed"
