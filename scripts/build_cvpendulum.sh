#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds SUNDIALS' own example cvPendulum_dns (CVODE BDF with the authors' projection function on
# the Cartesian pendulum, g = 13.7503716…, t in [0, 30]) against a SUNDIALS prefix, with ONE
# change: a timer around the CVode call of GetSol (the loop over the outputs runs once with the
# example's default nout = 1), printed after each run's statistics line as
#     cvode_seconds <wall seconds of the CVode calls>
# It is the expert's program that `dlm bench cvpendulum` holds the cvode-projection baseline
# against (docs/notes/baseline_credentials.md). SUNDIALS' file is never committed: it is taken from
# Debian's source package of the prefix's version at build time and patched by the sed below.
#
# Usage: scripts/build_cvpendulum.sh [SUNDIALS_PREFIX] [OUT_DIR]
#   SUNDIALS_PREFIX  default /opt/dlm/sundials-6.4.1 (6.4.1 or 7.1.1: the version is read from
#                    its sundials_config.h and selects the source package)
#   OUT_DIR          default ./cvpendulum; gets cvPendulum_dns-VERSION (the program) and
#                    cvPendulum_dns-VERSION.c (the patched source, for the record)
# Needs a deb-src entry (scripts/build_sundials.sh adds one), dpkg-dev and a C compiler. The
# program is compiled with -O2 like the optimised SUNDIALS (scripts/build_sundials.sh).
set -euo pipefail

prefix="${1:-/opt/dlm/sundials-6.4.1}"
out="${2:-cvpendulum}"
config="$prefix/include/sundials/sundials_config.h"
if [ ! -f "$config" ]; then
  echo "build_cvpendulum: no SUNDIALS in $prefix ($config missing)" >&2
  exit 1
fi
version=$(sed -n 's/^#define SUNDIALS_VERSION "\([0-9.]*\)".*/\1/p' "$config")
case "$version" in
  6.4.1) debian=6.4.1+dfsg1-3 ;;
  7.1.1) debian=7.1.1+dfsg1-10 ;;
  *) echo "build_cvpendulum: SUNDIALS $version in $prefix: only 6.4.1 and 7.1.1 are pinned" >&2
     exit 1 ;;
esac

mkdir -p "$out"
out=$(cd "$out" && pwd)
source_c="$out/cvPendulum_dns-$version.c"
program="$out/cvPendulum_dns-$version"

work=$(mktemp -d /tmp/dlm-cvpendulum-XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "== apt-get source sundials=$debian (for examples/cvode/serial/cvPendulum_dns.c)"
(cd "$work" && apt-get source -qq "sundials=$debian" >"$work/source.log" 2>&1) || {
  cat "$work/source.log" >&2
  echo "build_cvpendulum: no deb-src entry? scripts/build_sundials.sh adds one" >&2
  exit 1; }
original=$(find "$work" -maxdepth 6 -path "*/examples/cvode/serial/cvPendulum_dns.c" | head -n 1)
[ -n "$original" ] || { echo "build_cvpendulum: cvPendulum_dns.c not in the package" >&2; exit 1; }

# The timer: <time.h>, an accumulator declared beside GetSol's statistics, the CVode call of
# GetSol (the one with `tout`; RefSol's uses `tf`) between two clock_gettime calls, and one
# printed line after the statistics line (the statement ending in "ncfn, netf);").
sed -E \
  -e 's|^#include <math.h>$|#include <math.h>\n#include <time.h> /* dlm: the timer */|' \
  -e 's|^([[:space:]]*)long int nst, nfe, nsetups, nje, nfeLS, ncfn, netf;$|&\n\1double dlm_seconds = 0.0; /* dlm: wall time of the CVode calls */\n\1struct timespec dlm_t0, dlm_t1;|' \
  -e 's|^([[:space:]]*)retval = CVode\(cvode_mem, tout, yy, &t, CV_NORMAL\);$|\1clock_gettime(CLOCK_MONOTONIC, \&dlm_t0); /* dlm */\n&\n\1clock_gettime(CLOCK_MONOTONIC, \&dlm_t1); /* dlm */\n\1dlm_seconds += (double)(dlm_t1.tv_sec - dlm_t0.tv_sec) + 1e-9 * (double)(dlm_t1.tv_nsec - dlm_t0.tv_nsec);|' \
  -e 's|^([[:space:]]*.*ncfn, netf\);)$|\1\n  printf("cvode_seconds %.9e\\n", dlm_seconds); /* dlm */|' \
  "$original" >"$source_c"
added=$(diff "$original" "$source_c" | grep -c '^>' || true)
removed=$(diff "$original" "$source_c" | grep -c '^<' || true)
if [ "$added" != 7 ] || [ "$removed" != 0 ]; then
  echo "build_cvpendulum: the timer patch did not apply as expected ($added lines added," \
       "$removed removed; expected 7 and 0):" >&2
  diff "$original" "$source_c" >&2 || true
  exit 1
fi

echo "== compiling $program against $prefix"
${CC:-cc} -O2 -o "$program" "$source_c" -I"$prefix/include" -L"$prefix/lib" \
  -Wl,-rpath,"$prefix/lib" -lsundials_cvode -lsundials_sunlinsoldense -lsundials_sunmatrixdense \
  -lsundials_nvecserial $( [ "${version%%.*}" -ge 7 ] && echo -lsundials_core ) -lm
echo "== built $program (SUNDIALS $version, Debian source $debian; the patch: diff against the"
echo "   package's examples/cvode/serial/cvPendulum_dns.c adds the 7 lines marked 'dlm')"
