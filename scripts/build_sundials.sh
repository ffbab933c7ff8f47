#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds SUNDIALS 6.4.1 with optimisation from Debian's own source package into a private prefix
# (default /opt/dlm/sundials-6.4.1), where the project's plain `cmake -S . -B build` finds it.
#
# Why: Debian 12's libsundials is compiled without optimisation (its debian/rules passes
# -DCMAKE_C_FLAGS=-fcommon, which replaces dpkg's -O2; docs/sundials.md "Debian's build"). Every
# speed comparison against IDA and CVODE would otherwise measure compiler flags.
#
# What: ARKODE, CVODE and IDA with the KLU linear solver, shared libraries, CMake Release with
# -O2 (no -march=native: the binaries stay portable), 64-bit sunindextype as Debian's. LAPACK stays
# off as in Debian's build: SUNDIALS 6.4.1 passes its 64-bit sunindextype to LAPACK's 32-bit
# integers, so SUNDIALS' own dense solver (now optimised) serves. Not /usr/local: the libraries
# have the same names as Debian's.
#
# The source: `apt-get source sundials` (6.4.1+dfsg1-3). Where no deb-src entry exists, one is
# added in /etc/apt/sources.list.d/dlm-deb-src.sources with the URIs and suites of the system's own
# Debian sources. A marker file PREFIX/share/dlm/sundials-build.txt records how it was built;
# `dlm --version` reads it. A second run with the marker in place does nothing.
#
# Usage: scripts/build_sundials.sh [PREFIX]     (as root; needs dpkg-dev, cmake, a C compiler,
#                                                libsuitesparse-dev)
set -euo pipefail

prefix="${1:-/opt/dlm/sundials-6.4.1}"
version=6.4.1
marker="$prefix/share/dlm/sundials-build.txt"

if [ -f "$marker" ] && [ -f "$prefix/lib/cmake/sundials/SUNDIALSConfig.cmake" ]; then
  echo "== optimised SUNDIALS $version: already in $prefix"
  exit 0
fi

# A deb-src entry with the system's own URIs and suites, when none is enabled.
has_deb_src() {
  grep -hsE '^[[:space:]]*deb-src[[:space:]]' /etc/apt/sources.list /etc/apt/sources.list.d/*.list \
    >/dev/null && return 0
  grep -hsE '^[[:space:]]*Types:.*deb-src' /etc/apt/sources.list.d/*.sources >/dev/null
}
if ! has_deb_src; then
  out=/etc/apt/sources.list.d/dlm-deb-src.sources
  echo "== adding a deb-src entry (the system's own sources) in $out"
  tmp=$(mktemp)
  {
    # deb822 stanzas of Types: deb, copied as deb-src.
    for f in /etc/apt/sources.list.d/*.sources; do
      [ -f "$f" ] && [ "$f" != "$out" ] || continue
      awk 'BEGIN { RS = ""; ORS = "\n\n" }
           /(^|\n)Types:[^\n]*deb/ && /debian/ {
             sub(/Types:[^\n]*/, "Types: deb-src"); print }' "$f"
    done
    # One-line entries "deb [opts] URI suite components".
    grep -hsE '^[[:space:]]*deb[[:space:]]' /etc/apt/sources.list /etc/apt/sources.list.d/*.list |
      grep -i debian | sed -E 's/^[[:space:]]*deb[[:space:]]+(\[[^]]*\][[:space:]]+)?//' |
      while read -r uri suite components; do
        printf 'Types: deb-src\nURIs: %s\nSuites: %s\nComponents: %s\n\n' "$uri" "$suite" "$components"
      done || true
  } >"$tmp"
  if [ ! -s "$tmp" ]; then
    rm -f "$tmp"
    echo "build_sundials: found no Debian 'deb' source to copy as deb-src in /etc/apt" >&2
    exit 1
  fi
  install -m 644 "$tmp" "$out"
  rm -f "$tmp"
  apt-get update -qq
fi

work=$(mktemp -d /tmp/dlm-sundials-XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "== apt-get source sundials (Debian's source package) in $work"
(cd "$work" && apt-get source -qq sundials >"$work/source.log" 2>&1) || {
  cat "$work/source.log" >&2; exit 1; }
src=$(find "$work" -maxdepth 1 -type d -name "sundials-$version*" | head -n 1)
if [ -z "$src" ]; then
  echo "build_sundials: apt-get source did not give SUNDIALS $version:" >&2
  ls "$work" >&2
  exit 1
fi
debian_version=$(dpkg-parsechangelog -l "$src/debian/changelog" -S Version 2>/dev/null || echo unknown)

cflags="-O2 -DNDEBUG -fcommon"
echo "== configuring SUNDIALS $version ($debian_version): Release, $cflags, ARKODE CVODE IDA KLU"
cmake -S "$src" -B "$work/build" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS_RELEASE="$cflags" \
  -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib \
  -DBUILD_ARKODE=ON -DBUILD_CVODE=ON -DBUILD_IDA=ON \
  -DBUILD_CVODES=OFF -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF \
  -DBUILD_SHARED_LIBS=ON -DBUILD_STATIC_LIBS=OFF -DSUNDIALS_INDEX_SIZE=64 \
  -DENABLE_KLU=ON -DKLU_INCLUDE_DIR=/usr/include/suitesparse \
  -DKLU_LIBRARY_DIR="/usr/lib/$(gcc -print-multiarch)" \
  -DENABLE_LAPACK=OFF -DENABLE_MPI=OFF -DENABLE_OPENMP=OFF \
  -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_ENABLE_CXX=OFF -DEXAMPLES_INSTALL=OFF \
  -DCMAKE_INSTALL_RPATH="$prefix/lib" >"$work/configure.log" 2>&1 || {
  cat "$work/configure.log" >&2; exit 1; }
echo "== building and installing into $prefix"
cmake --build "$work/build" -j"$(nproc)" >"$work/build.log" 2>&1 || {
  tail -n 40 "$work/build.log" >&2; exit 1; }
cmake --install "$work/build" >"$work/install.log" 2>&1 || { cat "$work/install.log" >&2; exit 1; }

mkdir -p "$(dirname "$marker")"
cat >"$marker" <<EOF
optimised=yes
sundials_version=$version
debian_source=$debian_version
build_type=Release
c_flags=$cflags
index_size=64
packages=arkode cvode ida sunlinsolklu
built_by=scripts/build_sundials.sh
EOF
echo "== optimised SUNDIALS $version installed in $prefix"
