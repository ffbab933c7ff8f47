#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds SUNDIALS 6.4.1 or 7.1.1 with optimisation from Debian's own source package into a private
# prefix (default /opt/dlm/sundials-VERSION) that dlm's CMake finds (DLM_SUNDIALS_PREFIX).
#
# Why: Debian's libsundials is compiled without optimisation (docs/sundials.md "Debian's build");
# 7.1.1 is trixie's version, the target of the SUNDIALS 7 port (docs/notes/sundials7_api.md).
# What: CMake Release, -O2 -DNDEBUG -fcommon; ARKODE, CVODE, IDA, KLU; shared libraries; 64-bit
# index; no MPI (SUNComm is an int), OpenMP, LAPACK or examples. 7.1.1's source comes from a
# trixie deb-src entry (/etc/apt/sources.list.d/dlm-trixie-src.sources); no trixie binary is used.
# The marker PREFIX/share/dlm/sundials-build.txt (read by `dlm --version`) records the build; a
# second run with it in place does nothing.
#
# Usage: scripts/build_sundials.sh VERSION [PREFIX]    VERSION: 6.4.1 or 7.1.1. As root; needs
#        dpkg-dev, cmake, a C compiler, libsuitesparse-dev.
set -euo pipefail

usage() {
  echo "usage: $0 VERSION [PREFIX]   (VERSION: 6.4.1 or 7.1.1; PREFIX: /opt/dlm/sundials-VERSION)" >&2
  exit 2
}
[ $# -ge 1 ] && [ $# -le 2 ] || usage
version=$1
# Debian's source package of exactly that version, and the suite that has it.
case "$version" in
  6.4.1) debian_version=6.4.1+dfsg1-3;  suite=bookworm ;;
  7.1.1) debian_version=7.1.1+dfsg1-10; suite=trixie ;;
  *) echo "build_sundials: unsupported SUNDIALS version '$version'" >&2; usage ;;
esac
prefix="${2:-/opt/dlm/sundials-$version}"
case "$prefix" in /*) ;; *) prefix="$PWD/$prefix" ;; esac
marker="$prefix/share/dlm/sundials-build.txt"

if [ -f "$marker" ] && [ -f "$prefix/lib/cmake/sundials/SUNDIALSConfig.cmake" ]; then
  if ! grep -qx "sundials_version=$version" "$marker"; then
    echo "build_sundials: $prefix holds another SUNDIALS ($(grep sundials_version= "$marker"))" >&2
    exit 1
  fi
  echo "== optimised SUNDIALS $version: already in $prefix"
  exit 0
fi

# apt-get, run again with the sandbox user root when apt's sandbox user (_apt) cannot run gpgv
# although it is installed. Never marks a source trusted.
gpgv_msg='gpgv, gpgv2 or gpgv1 required for verification'
apt_opts=()
apt_get() {  # LOG apt-get-arguments...
  local log=$1; shift
  if apt-get "${apt_opts[@]}" "$@" >"$log" 2>&1 && ! grep -q "$gpgv_msg" "$log"; then return 0; fi
  if [ ${#apt_opts[@]} -eq 0 ] && grep -q "$gpgv_msg" "$log" && [ -x /usr/bin/gpgv ]; then
    echo "== apt's sandbox user cannot run gpgv: apt-get $1 again with APT::Sandbox::User=root"
    apt_opts=(-o APT::Sandbox::User=root)
    apt-get "${apt_opts[@]}" "$@" >"$log" 2>&1 && ! grep -q "$gpgv_msg" "$log" && return 0
  fi
  cat "$log" >&2
  return 1
}
have_source() {  # (not grep -q in a pipe: under pipefail apt-cache would die of SIGPIPE)
  local records
  records=$(apt-cache showsrc sundials 2>/dev/null) || return 1
  grep -qx "Version: $debian_version" <<<"$records"
}

# An enabled deb-src entry for SUITE (one-line or deb822).
has_deb_src() {
  grep -hsE "^[[:space:]]*deb-src[[:space:]]+(\[[^]]*\][[:space:]]+)?[^[:space:]]+[[:space:]]+$1([[:space:]]|$)" \
    /etc/apt/sources.list /etc/apt/sources.list.d/*.list >/dev/null && return 0
  awk -v s="$1" 'BEGIN { RS = ""; r = 1 }
    { t = 0; u = 0; n = split($0, L, "\n")
      for (i = 1; i <= n; i++) {
        if (L[i] ~ /^Types:.*deb-src/) t = 1
        if (L[i] ~ /^Enabled:[[:space:]]*no/) t = 0
        if (L[i] ~ /^Suites:/) { m = split(L[i], W, /[[:space:]]+/); for (j = 2; j <= m; j++) if (W[j] == s) u = 1 }
      }
      if (t && u) r = 0 }
    END { exit r }' /etc/apt/sources.list.d/*.sources 2>/dev/null
}

# The system's own Debian mirror: "URI SIGNED-BY" of its first "deb" entry for its own release
# (SIGNED-BY is "-" when the entry names no keyring file).
system_mirror() {
  local codename
  codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
  { awk -v s="$codename" 'BEGIN { RS = "" }
      { t = 0; u = 0; uri = ""; key = "-"; n = split($0, L, "\n")
        for (i = 1; i <= n; i++) {
          if (L[i] ~ /^Types:/) { m = split(L[i], W, /[[:space:]]+/); for (j = 2; j <= m; j++) if (W[j] == "deb") t = 1 }
          if (L[i] ~ /^Enabled:[[:space:]]*no/) t = 0
          if (L[i] ~ /^Suites:/) { m = split(L[i], W, /[[:space:]]+/); for (j = 2; j <= m; j++) if (W[j] == s) u = 1 }
          if (L[i] ~ /^URIs:/) { split(L[i], W, /[[:space:]]+/); uri = W[2] }
          if (L[i] ~ /^Signed-By:[[:space:]]*\//) { split(L[i], W, /[[:space:]]+/); key = W[2] }
        }
        if (t && u && uri != "") print uri, key }' /etc/apt/sources.list.d/*.sources 2>/dev/null
    grep -hsE '^[[:space:]]*deb[[:space:]]' /etc/apt/sources.list /etc/apt/sources.list.d/*.list |
      awk -v s="$codename" '{ key = "-"; k = 2
        if ($2 ~ /^\[/) {
          for (; k <= NF; k++) {
            o = $k; sub(/^\[/, "", o); sub(/\]$/, "", o)
            if (o ~ /^signed-by=/) { key = o; sub(/^signed-by=/, "", key) }
            if ($k ~ /\]$/) { k++; break }
          }
        }
        if ($(k + 1) == s) print $k, key }'
  } | head -n 1
}

if ! have_source; then
  if [ "$suite" = trixie ]; then
    # SUNDIALS 7.1.1 is in trixie only: a deb-src entry for trixie, the system's mirror and
    # keyring. Sources only, nothing is pinned: binaries still come from the system's release.
    out=/etc/apt/sources.list.d/dlm-trixie-src.sources
    if ! has_deb_src trixie; then
      read -r uri key <<<"$(system_mirror)" || true
      if [ -z "${uri:-}" ]; then
        echo "build_sundials: found no Debian 'deb' entry of this system in /etc/apt to copy" >&2
        exit 1
      fi
      echo "== adding a trixie deb-src entry ($uri) in $out"
      {
        printf 'Types: deb-src\nURIs: %s\nSuites: trixie\nComponents: main\n' "$uri"
        [ "$key" = - ] || printf 'Signed-By: %s\n' "$key"
      } >"$out.tmp"
      chmod 644 "$out.tmp"
      mv "$out.tmp" "$out"
    fi
  elif ! has_deb_src "$suite"; then
    # A deb-src entry with the system's own URIs and suites.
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
        while read -r uri suite_ components; do
          printf 'Types: deb-src\nURIs: %s\nSuites: %s\nComponents: %s\n\n' "$uri" "$suite_" "$components"
        done || true
    } >"$tmp"
    if [ ! -s "$tmp" ]; then
      rm -f "$tmp"
      echo "build_sundials: found no Debian 'deb' source to copy as deb-src in /etc/apt" >&2
      exit 1
    fi
    install -m 644 "$tmp" "$out"
    rm -f "$tmp"
  fi
  echo "== apt-get update"
  log=$(mktemp)
  apt_get "$log" update -qq || exit 1
  rm -f "$log"
  if ! have_source; then
    echo "build_sundials: apt knows no source package sundials $debian_version:" >&2
    apt-cache showsrc sundials 2>/dev/null | grep '^Version:' >&2 || true
    exit 1
  fi
fi

work=$(mktemp -d /tmp/dlm-sundials-XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "== apt-get source sundials=$debian_version (Debian's source package) in $work"
cd "$work"
apt_get "$work/source.log" source -qq "sundials=$debian_version" || exit 1
src=$(find "$work" -maxdepth 1 -type d -name "sundials-$version*" | head -n 1)
got=$( [ -n "$src" ] && dpkg-parsechangelog -l "$src/debian/changelog" -S Version 2>/dev/null || true)
if [ "$got" != "$debian_version" ]; then
  echo "build_sundials: apt-get source did not give sundials $debian_version (got '${got}'):" >&2
  ls "$work" >&2
  exit 1
fi

# SUNDIALS' defaults are kept for the rest. In 7.1.1 a Release build means
# SUNDIALS_ENABLE_ERROR_CHECKS=OFF and SUNDIALS_LOGGING_LEVEL=2 (errors and warnings); 6.4.1 has
# no error-check option and logging level 0.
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
if grep -qE '^#define SUNDIALS_MPI_ENABLED[[:space:]]+1' "$prefix/include/sundials/sundials_config.h"; then
  echo "build_sundials: $prefix was configured with MPI" >&2
  exit 1
fi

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
