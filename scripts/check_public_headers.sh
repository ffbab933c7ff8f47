#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The public surface of the installed package (docs/api.md): installs BUILD_DIR into a temporary
# prefix and fails when the installed headers differ from the set docs/api.md lists, when one of
# them does not compile on its own (C++17; dlm_c.h also as C99), or when a shared library exports
# a dlm symbol of the internals (namespace dlm::internal or a class of an internal header).
#
#   scripts/check_public_headers.sh BUILD_DIR [CXX] [CC]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(cd "${1:?usage: $0 BUILD_DIR [CXX] [CC]}" && pwd)
cxx="${2:-c++}"
cc="${3:-cc}"
work=$(mktemp -d /tmp/dlm-headers-XXXXXX)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
inc="$work/prefix/include"

# The set: every `dlm/NAME.h` in the first column of docs/api.md's table against the installed.
sed -n 's/^| `\(dlm\/[a-z0-9_]*\.h\)`.*/\1/p' docs/api.md | sort >"$work/documented"
(cd "$inc" && find dlm -name '*.h' | sort) >"$work/installed"
if ! diff -u "$work/documented" "$work/installed" >"$work/diff"; then
  echo "check_public_headers: the installed headers (+) differ from docs/api.md (-):" >&2
  cat "$work/diff" >&2
  exit 1
fi
count=$(wc -l <"$work/installed")
if [ "$count" -gt 25 ]; then
  echo "check_public_headers: $count headers installed; the public surface is at most 25" >&2
  exit 1
fi

# Each header alone, with only the include directories a consumer has.
sundials_inc=$(sed -n 's/^SUNDIALS_DIR:PATH=\(.*\)\/lib\/cmake\/sundials$/\1\/include/p' "$build/CMakeCache.txt")
flags=(-I"$inc" -I/usr/include/eigen3 -I"${sundials_inc:-/usr/include}")
failed=0
while read -r header; do
  if ! echo "#include \"$header\"" | "$cxx" -std=c++17 -fsyntax-only -Wall -Wextra -Werror \
         "${flags[@]}" -x c++ - 2>"$work/err"; then
    echo "check_public_headers: $header does not compile on its own (C++17):" >&2
    cat "$work/err" >&2
    failed=1
  fi
done <"$work/installed"
if ! echo '#include "dlm/dlm_c.h"' | "$cc" -std=c99 -fsyntax-only -Wall -Wextra -Werror -pedantic \
       "${flags[@]}" -x c - 2>"$work/err"; then
  echo "check_public_headers: dlm/dlm_c.h does not compile as C99:" >&2
  cat "$work/err" >&2
  failed=1
fi
[ "$failed" = 0 ] || exit 1

# The exported symbols: nothing of the internals.
internal_classes=$(sed -n 's/^class \([A-Z][A-Za-z0-9]*\)\b.*/\1/p' lib/dlm/internal/*.h \
                   adapters/dlm/internal/*.h | sort -u | paste -sd'|')
for lib in "$work"/prefix/lib*/libdlm_*.so; do
  if nm -DC --defined-only "$lib" | grep -E " dlm::(internal::|($internal_classes)::)" \
       >"$work/leaks"; then
    echo "check_public_headers: $(basename "$lib") exports internal symbols:" >&2
    head -20 "$work/leaks" >&2
    exit 1
  fi
done
echo "check_public_headers: $count public headers, each compiles alone; no internal symbol exported"
