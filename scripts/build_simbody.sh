#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds Simbody 3.7 from Debian's source package (3.7+dfsg-3, bookworm) at the optimisation dlm
# itself gets (-O3 -DNDEBUG) into a private prefix (default /opt/dlm/simbody-3.7), where dlm's
# CMake option DLM_WITH_SIMBODY finds it (docs/notes/simbody.md).
#
# Why: Debian's binary libsimbody is built without -DNDEBUG (Simbody's stage and cache checks run
# on every access), and Simbody's CMakeLists force Release to -O2; a comparison against it would
# measure compiler flags. The -O2 is rewritten to -O3 in the unpacked source before configuring.
# What: SimTKcommon, SimTKmath, SimTKsimbody as shared libraries, system LAPACK and BLAS; no
# examples, tests, visualizer or documentation. Debian's patches drop the default of
# SIMBODY_VISUALIZER_INSTALL_DIR, so it is set (to PREFIX/libexec/simbody, left empty).
# The marker PREFIX/share/dlm/simbody-build.txt records the build; a second run with it in place
# does nothing. Not part of scripts/quickstart.sh: it takes about 4 minutes with -j2.
#
# Usage: scripts/build_simbody.sh [PREFIX]    (as root; installs the Debian packages it needs:
#        build-essential cmake dpkg-dev liblapack-dev libblas-dev)
set -euo pipefail

prefix="${1:-/opt/dlm/simbody-3.7}"
case "$prefix" in /*) ;; *) prefix="$PWD/$prefix" ;; esac
version=3.7
debian_version=3.7+dfsg-3
marker="$prefix/share/dlm/simbody-build.txt"
config="$prefix/lib/cmake/simbody/SimbodyConfig.cmake"

if [ -f "$marker" ] && [ -f "$config" ]; then
  echo "== optimised Simbody $version: already in $prefix"
  exit 0
fi

# The build dependencies without the visualizer's (freeglut, Xi, Xmu) and the documentation's.
packages=(build-essential cmake dpkg-dev xz-utils liblapack-dev libblas-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq || true
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

have_source() {  # (not grep -q in a pipe: under pipefail apt-cache would die of SIGPIPE)
  local records
  records=$(apt-cache showsrc simbody 2>/dev/null) || return 1
  grep -qx "Version: $debian_version" <<<"$records"
}
if ! have_source; then
  apt-get update -qq || true
fi
if ! have_source; then
  echo "build_simbody: apt knows no source package simbody $debian_version. It needs a deb-src" >&2
  echo "entry for bookworm (scripts/build_sundials.sh adds one from the system's own sources)." >&2
  exit 1
fi

work=$(mktemp -d /tmp/dlm-simbody-XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "== apt-get source simbody=$debian_version (Debian's source package) in $work"
(cd "$work" && apt-get source -qq "simbody=$debian_version" >"$work/source.log" 2>&1) || {
  cat "$work/source.log" >&2; exit 1; }
src=$(find "$work" -maxdepth 1 -type d -name "simbody-$version*" | head -n 1)
got=$( [ -n "$src" ] && dpkg-parsechangelog -l "$src/debian/changelog" -S Version 2>/dev/null || true)
if [ "$got" != "$debian_version" ]; then
  echo "build_simbody: apt-get source did not give simbody $debian_version (got '${got}'):" >&2
  ls "$work" >&2
  exit 1
fi

# Simbody's CMakeLists set CMAKE_{C,CXX}_FLAGS_RELEASE to "-DNDEBUG -O2 ..." with FORCE, so a
# -D on the command line cannot change them: the two lines are rewritten, and must both be there.
n=$(grep -c '"-DNDEBUG -O2 \${GCC_OPT_ENABLE}' "$src/CMakeLists.txt" || true)
if [ "$n" != 2 ]; then
  echo "build_simbody: expected 2 Release lines with -O2 in CMakeLists.txt, found $n" >&2
  exit 1
fi
sed -i 's/"-DNDEBUG -O2 \${GCC_OPT_ENABLE}/"-DNDEBUG -O3 ${GCC_OPT_ENABLE}/' "$src/CMakeLists.txt"
flags="-O3 -DNDEBUG"

echo "== configuring Simbody $version ($debian_version): Release, $flags, no examples/tests/visualizer"
cmake -S "$src" -B "$work/build" \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib \
  -DBUILD_DYNAMIC_LIBRARIES=ON -DBUILD_STATIC_LIBRARIES=OFF \
  -DBUILD_EXAMPLES=OFF -DBUILD_TESTING=OFF -DBUILD_VISUALIZER=OFF -DINSTALL_DOCS=OFF \
  -DSIMBODY_VISUALIZER_INSTALL_DIR="$prefix/libexec/simbody" \
  -DCMAKE_INSTALL_RPATH="$prefix/lib" >"$work/configure.log" 2>&1 || {
  cat "$work/configure.log" >&2; exit 1; }
release_flags=$(sed -n 's/^CMAKE_CXX_FLAGS_RELEASE:[A-Z]*=//p' "$work/build/CMakeCache.txt" |
                tr -d "'" | xargs)
case " $release_flags " in
  *" -O3 "*) ;;
  *) echo "build_simbody: CMAKE_CXX_FLAGS_RELEASE is '$release_flags', not -O3" >&2; exit 1 ;;
esac
# What the compiler really gets, in the flags of one target.
flags_make=$(find "$work/build" -path '*SimTKcommon.dir/flags.make' | head -n 1)
if ! grep -q -- '-O3' "$flags_make" || grep -q -- '-O2' "$flags_make"; then
  echo "build_simbody: $flags_make does not compile with -O3 alone:" >&2
  grep CXX_FLAGS "$flags_make" >&2
  exit 1
fi
jobs="${JOBS:-$(nproc)}"
echo "== building with -j$jobs and installing into $prefix"
cmake --build "$work/build" -j"$jobs" >"$work/build.log" 2>&1 || {
  tail -n 40 "$work/build.log" >&2; exit 1; }
cmake --install "$work/build" >"$work/install.log" 2>&1 || { cat "$work/install.log" >&2; exit 1; }
[ -f "$config" ] || { echo "build_simbody: no $config after install" >&2; exit 1; }

mkdir -p "$(dirname "$marker")"
cat >"$marker" <<EOF
optimised=yes
simbody_version=$version
debian_source=$debian_version
build_type=Release
cxx_flags_release=$release_flags
libraries=SimTKcommon SimTKmath SimTKsimbody
lapack=system liblapack libblas
visualizer=no
built_by=scripts/build_simbody.sh
EOF
echo "== optimised Simbody $version installed in $prefix"
