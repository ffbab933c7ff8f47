# SPDX-License-Identifier: BSD-3-Clause
# Checks that the layers' includes run one way (docs/architecture.md "Layers"):
#
#   lib/ (core)  <-  adapters/  <-  comparisons/  <-  apps/dlm/ (the dlm program)
#   lib/         <-  apps/cli/ (command-line support)  <-  comparisons/, apps/dlm/
#
# Every quoted include of a file under lib/, adapters/, apps/ or comparisons/ is resolved (the
# file's own directory, then the include roots lib/, adapters/, comparisons/ and the repository
# root, the order the compiler searches them) and the layer it lands in must be one the including
# layer may use. tests/, benchmarks/ and fuzz/ sit on top of everything and are not checked.
# Prints each offending line and exits 1; exits 0 when every include runs down the layers.
#
#   python3 scripts/check_layers.py [repository root]
import os
import re
import sys

# The layers a layer may include from (itself included).
ALLOWED = {
    'lib': {'lib'},
    'adapters': {'lib', 'adapters'},
    'apps/cli': {'lib', 'apps/cli'},
    'comparisons': {'lib', 'adapters', 'apps/cli', 'comparisons'},
    'apps/dlm': {'lib', 'adapters', 'apps/cli', 'comparisons', 'apps/dlm'},
}
INCLUDE_ROOTS = ['lib', 'adapters', 'comparisons', '']
# Generated into the build tree (version.h from lib/dlm/version.h.in, the export headers by
# CMake): part of the layer whose library they belong to.
GENERATED = {'dlm/version.h': 'lib', 'dlm/core_export.h': 'lib', 'dlm/adapters_export.h': 'adapters'}
INCLUDE = re.compile(r'^#\s*include\s*"([^"]+)"')


def layer_of(path):
    """The layer of a repository-relative path, or None outside every layer."""
    for layer in sorted(ALLOWED, key=len, reverse=True):
        if path == layer or path.startswith(layer + '/'):
            return layer
    return None


def resolve(root, source, included):
    """The repository-relative path an include of `source` resolves to, or None."""
    for base in [os.path.dirname(source)] + INCLUDE_ROOTS:
        candidate = os.path.normpath(os.path.join(base, included))
        if os.path.isfile(os.path.join(root, candidate)):
            return candidate
    return None


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..')
    failures = 0
    for top in ['lib', 'adapters', 'apps', 'comparisons']:
        for directory, _, names in sorted(os.walk(os.path.join(root, top))):
            for name in sorted(names):
                if not name.endswith(('.h', '.cc', '.c')):
                    continue
                source = os.path.relpath(os.path.join(directory, name), root)
                here = layer_of(source)
                with open(os.path.join(root, source), encoding='utf-8') as f:
                    for number, line in enumerate(f, 1):
                        match = INCLUDE.match(line)
                        if not match:
                            continue
                        included = match.group(1)
                        resolved = resolve(root, source, included)
                        there = GENERATED.get(included) or (resolved and layer_of(resolved))
                        if there in ALLOWED.get(here, set()):
                            continue
                        failures += 1
                        where = resolved or 'not found in any layer'
                        print(f'check_layers: {source}:{number} ({here}) includes "{included}" '
                              f'({where}, layer {there}); {here} may include only from '
                              f'{", ".join(sorted(ALLOWED.get(here, set())))}', file=sys.stderr)
    if failures:
        return 1
    print('check_layers: every include runs down the layers')
    return 0


if __name__ == '__main__':
    sys.exit(main())
