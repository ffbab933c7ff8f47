#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Checks the installed package as a user gets it: installs the build in BUILD_DIR (default build)
# into a temporary prefix, checks that no installed file refers to the source or build tree,
# that no installed header includes Boost or a dlm header that is not installed, that the
# libraries carry a SOVERSION, then configures, builds and runs examples/downstream against that
# prefix ONLY (the CMake package registry is off and dlm exports nothing from its build tree),
# builds the same program with `pkg-config --cflags --libs dlm`, checks that a project on another
# SUNDIALS major version (when one is installed) is stopped by find_package(dlm) and by
# dlm/version.h, and runs the installed `dlm`
# (`dlm run` and the plot-producing `dlm paper`) from a MOVED copy of the prefix, with no source
# path in the program. Also checks that share/doc/dlm holds the documents and the C examples,
# and compiles one installed example with pkg-config. Exits non-zero on the first failure.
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

missing=0
for header in $(find "$prefix/include/dlm" -name '*.h'); do
  for included in $(sed -n 's/^#[[:space:]]*include[[:space:]]*"\(dlm\/[^"]*\)".*/\1/p' "$header"); do
    if [ ! -f "$prefix/include/$included" ]; then
      echo "check_package: $header includes $included, which is not installed" >&2
      missing=1
    fi
  done
done
[ "$missing" = 0 ] || exit 1
# The documents and the C examples (cmake/DlmPackage.cmake): every one the source tree has.
docdir="$prefix/share/doc/dlm"
for file in LICENSE README.md $(cd "$src" && ls docs/*.md docs/notes/*.md) \
    $(cd "$src/adapters/examples" && ls *.c *.h | sed 's|^|examples/|'); do
  if [ ! -f "$docdir/$file" ]; then
    echo "check_package: $docdir/$file is not installed" >&2
    missing=1
  fi
done
if ls "$docdir"/docs/notes/*.csv "$docdir"/docs/notes/*/*.csv >/dev/null 2>&1; then
  echo "check_package: the notes' CSVs are installed into $docdir" >&2
  missing=1
fi
[ "$missing" = 0 ] || exit 1
for lib in dlm_core dlm_adapters; do
  if ! ls "$prefix"/lib*/lib$lib.so.* >/dev/null 2>&1; then
    echo "check_package: lib$lib has no versioned shared library (SOVERSION) in $prefix" >&2
    exit 1
  fi
done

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

echo "== the same program with pkg-config"
pcdir=$(dirname "$(find "$prefix" -name dlm.pc | head -1)")
# shellcheck disable=SC2046
g++ -std=c++17 -O1 "$src/examples/downstream/main.cc" -o "$work/pendulum_pkgconfig" \
  $(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs dlm)
"$work/pendulum_pkgconfig"
# An installed C example, compiled from share/doc/dlm/examples as a user would copy it.
# shellcheck disable=SC2046
gcc -std=c99 -O1 "$docdir/examples/c_pendulum.c" -o "$work/c_pendulum_pkgconfig" \
  $(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs dlm) -lm
"$work/c_pendulum_pkgconfig" >/dev/null

# A program on another SUNDIALS major version than dlm's must stop at configure or compile time,
# not at link or run time: find_package(dlm) names both versions, dlm/version.h has an #error.
built=$(sed -n 's/^#define DLM_SUNDIALS_VERSION_MAJOR //p' "$prefix/include/dlm/version.h")
other=""
for candidate in /opt/dlm/sundials-7.1.1 /opt/dlm/sundials-6.4.1 /usr; do
  config="$candidate/include/sundials/sundials_config.h"
  major=$(sed -n 's/^#define SUNDIALS_VERSION_MAJOR //p' "$config" 2>/dev/null)
  if [ -n "$major" ] && [ "$major" != "$built" ] &&
     [ -f "$candidate/lib/cmake/sundials/SUNDIALSConfig.cmake" -o "$candidate" = /usr ]; then
    other=$candidate
    break
  fi
done
if [ -z "$other" ]; then
  echo "== no SUNDIALS of another major version than $built installed: mismatch checks skipped"
else
  echo "== another SUNDIALS major version ($other) is refused"
  other_dir=$(dirname "$(find "$other/lib" -path '*cmake/sundials/SUNDIALSConfig.cmake' | head -1)")
  if cmake -S "$src/examples/downstream" -B "$work/mismatch" -DCMAKE_PREFIX_PATH="$prefix" \
       -DSUNDIALS_DIR="$other_dir" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/mismatch.log" 2>&1 ||
     ! grep -q "was built against SUNDIALS $built" "$work/mismatch.log"; then
    echo "check_package: find_package(dlm) with SUNDIALS_DIR=$other_dir did not stop naming both" \
         "versions" >&2
    cat "$work/mismatch.log" >&2
    exit 1
  fi
  grep -A2 "was built against" "$work/mismatch.log"
  printf '#include <dlm/version.h>\nint main() { return 0; }\n' >"$work/mismatch.cc"
  if g++ -std=c++17 -fsyntax-only -I"$prefix/include" -I"$other/include" "$work/mismatch.cc" \
       >"$work/mismatch_cc.log" 2>&1 || ! grep -q "#error" "$work/mismatch_cc.log"; then
    echo "check_package: dlm/version.h compiled with the SUNDIALS headers of $other" >&2
    cat "$work/mismatch_cc.log" >&2
    exit 1
  fi
  grep -m1 "#error" "$work/mismatch_cc.log"
fi

if [ -x "$prefix/bin/dlm" ]; then
  echo "== the installed dlm, from a moved prefix"
  if grep -qF "$src" "$prefix/bin/dlm"; then
    echo "check_package: the installed dlm has the source path $src compiled in" >&2
    exit 1
  fi
  mv "$prefix" "$work/moved"
  (cd "$work" && env -u DLM_PLOT_DIR "$work/moved/bin/dlm" run --step 0.01 --t-end 0.1 >/dev/null)
  (cd "$work" && env -u DLM_PLOT_DIR "$work/moved/bin/dlm" paper --out "$work/paper" >/dev/null)
  if [ ! -s "$work/paper/d_order.png" ]; then
    echo "check_package: dlm paper from the moved prefix wrote no d_order.png" >&2
    exit 1
  fi
fi
echo "== package check passed"
