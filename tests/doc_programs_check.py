"""The programs and outputs shown in the docs are the real ones.

    /usr/bin/python3 tests/doc_programs_check.py DOC.md NAME SOURCE BINARY [ARG...]

In DOC.md, the fenced block after `<!-- program: NAME -->` must equal SOURCE, and the fenced block
after `<!-- output: NAME -->` must be what BINARY prints (its standard error, then its standard
output), run in a fresh temporary folder with the ARGs (`{source}` in them stands for SOURCE: a
scene file is the "program" of examples/scene): the same words, and every number within 1e-3
relative of the printed one. A doc whose program or output went stale fails here.
"""
import math
import re
import subprocess
import sys
import tempfile

NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def block_after(text, marker, path):
    at = text.find(marker)
    assert at >= 0, f"{path}: no {marker}"
    start = text.index("```", at)
    start = text.index("\n", start) + 1
    end = text.index("```", start)
    return text[start:end]


def same_line(shown, actual):
    if NUMBER.sub("#", shown) != NUMBER.sub("#", actual):
        return False
    for a, b in zip(NUMBER.findall(shown), NUMBER.findall(actual)):
        x, y = float(a), float(b)
        if not math.isclose(x, y, rel_tol=1e-3, abs_tol=0.0):
            return False
    return True


def main():
    doc, name, source, binary = sys.argv[1:5]
    args = [a.replace("{source}", source) for a in sys.argv[5:]]
    text = open(doc).read()
    code = block_after(text, f"<!-- program: {name} -->", doc)
    assert code == open(source).read(), f"{doc}: the program shown differs from {source}"
    shown = [l for l in block_after(text, f"<!-- output: {name} -->", doc).splitlines() if l]
    with tempfile.TemporaryDirectory() as work:
        run = subprocess.run([binary] + args, cwd=work, capture_output=True, text=True,
                             timeout=600)
    assert run.returncode == 0, f"{binary} failed: {run.stderr}"
    actual = [l for l in (run.stderr + run.stdout).splitlines() if l]
    assert len(shown) == len(actual), f"{doc}: shows {len(shown)} lines, {binary} printed:\n" + \
        "\n".join(actual)
    for s, a in zip(shown, actual):
        assert same_line(s, a), f"{doc}: shows\n  {s}\nbut {binary} printed\n  {a}"
    print(f"{doc}: {name} program and its {len(actual)} output lines are current")


if __name__ == "__main__":
    main()
