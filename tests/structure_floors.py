"""design.md's structure picture against the code. Each source file and header sits on a floor,
and it may include only Lamina headers of its own floor or a lower one. A header's floor is the
directory of its .cpp (or the table below, for header-only ones). Each header opens with a
comment that says what it owns. Fails with the offending include lines."""
import os
import re
import sys

ROOT = os.environ.get("LAMINA_SOURCE", os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FLOORS = ["base", "rheology", "mesh", "material", "particles", "stokes", "io", "scenes", "simulation", "apps"]
HEADER_ONLY = {"coefficient": "material", "field_layout": "mesh", "kernels": "stokes", "quadrature": "stokes",
               "donea_huerta": "scenes", "fletcher": "scenes", "solcx": "scenes", "app": "simulation",
               "particle_stress": "particles", "material": "material", "rheology": "rheology", "scene": "scenes"}

floor_of = {}
for d in FLOORS:
    path = os.path.join(ROOT, "src", d)
    for f in os.listdir(path) if os.path.isdir(path) else []:
        if f.endswith(".cpp"):
            floor_of.setdefault(f[:-4], d)
floor_of.update(HEADER_ONLY)

problems = []
include = re.compile(r'#include "lamina/(\w+)\.hpp"')
headers = sorted(f[:-4] for f in os.listdir(os.path.join(ROOT, "include", "lamina")) if f.endswith(".hpp"))
files = [(os.path.join(ROOT, "include", "lamina", h + ".hpp"), h) for h in headers]
for d in FLOORS:
    path = os.path.join(ROOT, "src", d)
    files += [(os.path.join(path, f), None) for f in sorted(os.listdir(path)) if f.endswith(".cpp")] if os.path.isdir(path) else []
for path, header in files:
    own = floor_of.get(header) if header else os.path.basename(os.path.dirname(path))
    if own is None:
        problems.append(f"{os.path.relpath(path, ROOT)}: no floor (add its .cpp to a floor or to HEADER_ONLY)")
        continue
    text = open(path).read()
    for n, line in enumerate(text.splitlines(), 1):
        m = include.search(line)
        if m and m.group(1) in floor_of and FLOORS.index(floor_of[m.group(1)]) > FLOORS.index(own):
            problems.append(f"{os.path.relpath(path, ROOT)}:{n}: {own} includes {m.group(1)}.hpp of {floor_of[m.group(1)]}")
    if header and not text.lstrip().startswith("//"):
        problems.append(f"{os.path.relpath(path, ROOT)}: the header does not open with a comment saying what it owns")
for p in problems:
    print("FAIL", p)
print(f"{len(files)} files on {len(FLOORS)} floors: {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
