#!/usr/bin/python3
"""The modules' include rule (doc/architecture.md): a module includes only
itself and the modules below it. Lists every include that points upward or
sideways, and exits non-zero if there is one."""
import os
import re
import sys

# lower levels first; modules on one level do not include each other
LEVELS = {"base": 0, "mesh": 1, "discretization": 2, "contact": 3,
          "mechanics": 4, "thermal": 4, "coupling": 5, "output": 6,
          "simulator": 7}

root = sys.argv[1]
bad = []
for top in ("include/fdem", "source"):
    for module in LEVELS:
        folder = os.path.join(root, top, module)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            path = os.path.join(folder, name)
            for n, line in enumerate(open(path), 1):
                m = re.match(r"#include <fdem/(\w+)/", line)
                if not m:
                    continue
                other = m.group(1)
                if other not in LEVELS:
                    bad.append(f"{path}:{n}: unknown module '{other}'")
                elif other != module and LEVELS[other] >= LEVELS[module]:
                    bad.append(f"{path}:{n}: {module} includes {other}")
modules = set(os.listdir(os.path.join(root, "include/fdem")))
for extra in sorted(modules - set(LEVELS)):
    bad.append(f"include/fdem/{extra}: a module without a level")
print("\n".join(bad) if bad else "every include points downward")
sys.exit(1 if bad else 0)
