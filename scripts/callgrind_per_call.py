#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Instructions per call of one function in a callgrind profile: its inclusive Ir divided by the
number of calls its callers made (callgrind_annotate --tree=caller), e.g. the IDA residual:

  valgrind --tool=callgrind --callgrind-out-file=cg.out build/dlm run --problem andrews \\
      --solver ida-index2 --rtol 1e-6 --atol 1e-6 --t-end 0.03 --output-every 0.03
  scripts/callgrind_per_call.py cg.out 'dlm::IdaBaseline::Residual\\(double'

The pattern is a Python regular expression matched against the function's name as
callgrind_annotate prints it (after '???:' for code without debug information)."""
import re
import subprocess
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    out, pattern = sys.argv[1], sys.argv[2]
    text = subprocess.run(["callgrind_annotate", "--threshold=100", "--inclusive=yes",
                           "--tree=caller", out], capture_output=True, text=True, check=True).stdout
    found = False
    for block in text.split("\n\n"):
        lines = block.strip("\n").split("\n")
        own = [l for l in lines if re.search(r"\*\s+(\?\?\?:)?" + pattern, l)]
        if not own:
            continue
        inclusive = int(own[0].split()[0].replace(",", ""))
        calls = 0
        for line in lines:
            m = re.search(r"^\s*[\d,]+ \([ \d.%]+\)\s+<.*\(([\d,]+)x\)", line)
            if m:
                calls += int(m.group(1).replace(",", ""))
        if calls:
            found = True
            name = own[0].split("*", 1)[1].strip()[:100]
            print(f"{inclusive / calls:.0f} instructions per call ({inclusive} over {calls} "
                  f"calls): {name}")
    if not found:
        sys.exit(f"no function matching {pattern!r} with callers in {out}")


if __name__ == "__main__":
    main()
