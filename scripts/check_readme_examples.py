#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The README's code blocks are the example programs that ctest compiles and runs.

Every block between `<!-- example: PATH -->` and `<!-- /example -->` in README.md must be a
contiguous run of lines of PATH (a file of the repository). Prints each block that is not and
exits 1; exits 0 when every block matches, and 1 when the README has no such block at all.

    python3 scripts/check_readme_examples.py [repository root]
"""
import os
import re
import sys

BLOCK = re.compile(r'<!-- example: (\S+) -->\n```[a-z+]*\n(.*?)```\n<!-- /example -->', re.S)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..')
    with open(os.path.join(root, 'README.md'), encoding='utf-8') as f:
        readme = f.read()
    blocks = BLOCK.findall(readme)
    if not blocks:
        print('check_readme_examples: README.md has no <!-- example: PATH --> block')
        return 1
    failures = 0
    for path, code in blocks:
        with open(os.path.join(root, path), encoding='utf-8') as f:
            source = f.read().split('\n')
        lines = code.rstrip('\n').split('\n')
        found = any(source[i:i + len(lines)] == lines for i in range(len(source) - len(lines) + 1))
        if found:
            print(f'check_readme_examples: {len(lines)} lines of {path}: match')
        else:
            print(f'check_readme_examples: the README block from {path} is not a contiguous run '
                  f'of that file ({len(lines)} lines; first: {lines[0]!r}); copy it again')
            failures += 1
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
