#!/usr/bin/env python3
"""Checks that the headers in include/viscodem/ include only downwards in the layer order
(docs/architecture.md, "Layers"):

    core <- detect, contact, integrate, boundary <- simulation <- measure, sample, calibrate
         <- io <- oilsand, scene <- viscodem.hpp (the umbrella)

A header may include headers of its own module and of any lower layer; modules of one layer do not
include each other. Prints every include that goes against the order (file, line, the include,
the two modules) and exits 1 if there is any; exits 2 on a header that belongs to no module.

    check_layers.py [INCLUDE_DIR]      (default: include/ beside this script's folder)
    check_layers.py --self-test         plants violations in a scratch tree: each must be found
"""
import pathlib
import re
import sys
import tempfile

# Module -> layer. simulation is simulation.hpp, simulation_policies.hpp and the folder simulation/.
LAYERS = {
    "core": 0,
    "detect": 1, "contact": 1, "integrate": 1, "boundary": 1,
    "simulation": 2,
    "measure": 3, "sample": 3, "calibrate": 3,
    "io": 4,
    "oilsand": 5, "scene": 5,
    "umbrella": 6,
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](viscodem/[^">]+)[">]')


def module_of(rel):
    """rel: a path below include/, e.g. viscodem/measure/stress.hpp."""
    parts = pathlib.PurePosixPath(rel).parts
    if len(parts) < 2 or parts[0] != "viscodem":
        return None
    if len(parts) == 2:  # a header directly in viscodem/
        if parts[1] == "viscodem.hpp":
            return "umbrella"
        if parts[1].startswith("simulation"):
            return "simulation"
        return None
    return parts[1] if parts[1] in LAYERS else None


def allowed(source, target):
    return source == target or LAYERS[target] < LAYERS[source]


def check(root):
    """Prints what is wrong under root/viscodem; returns the exit status."""
    headers = sorted(root.joinpath("viscodem").rglob("*.hpp"))
    if not headers:
        print(f"check_layers: no headers under {root}/viscodem")
        return 2
    violations, unknown, includes = [], [], 0
    for path in headers:
        rel = path.relative_to(root).as_posix()
        source = module_of(rel)
        if source is None:
            unknown.append(f"{rel} is outside every module (add its folder to LAYERS)")
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            includes += 1
            target_rel = m.group(1)
            target = module_of(target_rel)
            if target is None:
                unknown.append(f"{rel}:{number}: includes {target_rel}, which is outside every "
                               f"module (add its folder to LAYERS)")
            elif not root.joinpath(target_rel).is_file():
                unknown.append(f"{rel}:{number}: includes {target_rel}, which does not exist")
            elif not allowed(source, target):
                kind = "a module of the same layer" if LAYERS[target] == LAYERS[source] \
                    else "a higher layer"
                violations.append(f"{rel}:{number}: includes {target_rel}: {source} (layer "
                                  f"{LAYERS[source]}) must not depend on {target} (layer "
                                  f"{LAYERS[target]}, {kind})")
    for u in unknown:
        print(f"check_layers: {u}")
    for v in violations:
        print(v)
    if unknown:
        return 2
    if violations:
        print(f"check_layers: {len(violations)} include(s) against the layer order "
              f"(docs/architecture.md, \"Layers\")")
        return 1
    print(f"check_layers: {len(headers)} headers, {includes} viscodem includes, all downwards")
    return 0


def self_test():
    """The check must pass a tree that includes downwards and fail each planted violation."""
    clean = {
        "viscodem/core/a.hpp": "",
        "viscodem/core/b.hpp": '#include "viscodem/core/a.hpp"\n',
        "viscodem/contact/law.hpp": '#include "viscodem/core/a.hpp"\n',
        "viscodem/simulation.hpp": '#include "viscodem/contact/law.hpp"\n',
        "viscodem/simulation/part.hpp": '#include "viscodem/simulation.hpp"\n',
        "viscodem/io/out.hpp": '  #  include <viscodem/simulation/part.hpp>\n'
                               '// #include "viscodem/oilsand/x.hpp" (a comment)\n',
        "viscodem/viscodem.hpp": '#include "viscodem/io/out.hpp"\n',
    }
    planted = {
        "upwards": ("viscodem/core/b.hpp", '#include "viscodem/io/out.hpp"\n', 1),
        "same layer": ("viscodem/contact/law.hpp", '#include "viscodem/boundary/w.hpp"\n', 1),
        "unknown module": ("viscodem/core/b.hpp", '#include "viscodem/extra/y.hpp"\n', 2),
        "missing header": ("viscodem/io/out.hpp", '#include "viscodem/core/none.hpp"\n', 2),
    }
    failures = []

    def run(files):
        with tempfile.TemporaryDirectory() as tmp:
            for rel, text in files.items():
                path = pathlib.Path(tmp, rel)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text, encoding="utf-8")
            return check(pathlib.Path(tmp))

    if run(clean) != 0:
        failures.append("the clean tree was refused")
    for name, (rel, line, status) in planted.items():
        files = dict(clean)
        files["viscodem/boundary/w.hpp"] = '#include "viscodem/core/a.hpp"\n'
        files[rel] = files.get(rel, "") + line
        got = run(files)
        if got != status:
            failures.append(f"{name}: exit {got}, expected {status}")
    for f in failures:
        print(f"check_layers self-test: {f}")
    print("check_layers self-test: " + ("FAILED" if failures else "every planted violation found"))
    return 1 if failures else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    return check(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                              pathlib.Path(__file__).resolve().parent.parent / "include"))


if __name__ == "__main__":
    sys.exit(main())
