#!/usr/bin/env python3
"""KernelMutants.HintsNeverDecideTheVerdict: scripts/mutate.py's `killed-by:` hints only change
how fast a verdict comes. A mutant whose hint names a test that does not catch it (here: a test
that does not exist, so the filter runs nothing and passes) must still be killed by the full run,
reported as a stale hint, and --update-hints must write the test that did kill it into the list.
A hint naming an executable that is not among the mutant's tests is a broken list (exit 2).

Usage: mutate_hints_test.py BUILD_DIR
"""

import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
MUTATE = os.path.join(os.path.dirname(HERE), "scripts", "mutate.py")

LIST = """tests: kernel_lights_test
root: kernels

[lambert-min]
file: brdf.h
old: return fmax(NoL, 0.0f);
new: return fmin(NoL, 0.0f);
why: Lambert's max(0, N·vL) becomes min(0, N·vL)
{hint}
"""


def run(build, list_path, *extra):
    cmd = [sys.executable, MUTATE, "--build", build, "--jobs", "1", "--list", list_path] + list(
        extra)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


def main():
    build = os.path.abspath(sys.argv[1])
    failures = []
    with tempfile.TemporaryDirectory(prefix="mutate-hints-") as tmp:
        # The list's root is relative to the source tree, as in scripts/mutants/kernels.txt.
        stale = os.path.join(tmp, "stale.txt")
        with open(stale, "w", encoding="utf-8") as f:
            f.write(LIST.format(hint="killed-by: kernel_lights_test NoSuchSuite.NoSuchTest"))
        rc, out = run(build, stale, "--update-hints")
        if rc != 0:
            failures.append(f"a stale hint: expected exit 0 (killed), got {rc}")
        if "stale hint" not in out:
            failures.append("a stale hint: the report does not say the hint was stale")
        if "1 killed" not in out:
            failures.append("a stale hint: the mutant was not killed")
        with open(stale, encoding="utf-8") as f:
            written = f.read()
        hints = [l for l in written.splitlines() if l.startswith("killed-by:")]
        if len(hints) != 1 or "NoSuchSuite" in hints[0] or not hints[0].startswith(
                "killed-by: kernel_lights_test Kernel"):
            failures.append(f"--update-hints: expected one new killed-by line, got {hints}")

        # The rewritten list runs again, now killed at the first try.
        rc2, out2 = run(build, stale)
        if rc2 != 0 or "1 killed at the first try" not in out2:
            failures.append(f"the updated hint: expected a kill at the first try, got exit {rc2}")

        broken = os.path.join(tmp, "broken.txt")
        with open(broken, "w", encoding="utf-8") as f:
            f.write(LIST.format(hint="killed-by: kernel_env_test Some.Test"))
        rc3, out3 = run(build, broken, "--check")
        if rc3 != 2 or "not one of its tests" not in out3:
            failures.append(f"a hint outside the mutant's tests: expected exit 2, got {rc3}")
    for f in failures:
        print("FAILED:", f)
    if failures:
        print("--- last output ---\n" + out + "\n" + out2)
        return 1
    print("ok: a stale hint falls back to the full run; --update-hints rewrites it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
