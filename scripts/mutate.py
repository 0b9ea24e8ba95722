#!/usr/bin/env python3
"""Mutation testing for clshade: does the test suite notice when the code is wrong?

Each mutant is one textual replacement in one source file (scripts/mutants/*.txt). For every
mutant the script applies it to a copy of the sources, runs the test executables that should
notice, and reports the mutant KILLED (some test failed, crashed or timed out) or SURVIVED (every
test still passed: either a gap in the tests or an equivalent mutant; docs/testing.md).

Two modes:
  kernel mode (default; scripts/mutants/kernels.txt): the OpenCL kernels need no rebuild. The
    binaries load kernel sources from $CLSHADE_KERNEL_DIR when it is set (host/gpu/
    kernel_sources.cpp), so each mutant gets its own copy of kernels/, its own PoCL cache and
    its own program-binary cache in a temporary folder, and the already built test executables
    run against it. Mutants run --jobs at a time; within a mutant the executables run one after
    the other, cheapest first, so that the later ones reuse the programs the first one compiled
    and the run stops at the first executable that fails.
  --rebuild (scripts/mutants/host.txt): C++ mutants. The source tree (git ls-files, tracked and
    untracked-but-not-ignored files as they are in the working tree; with --commit REV, the
    committed tree of REV instead) is copied to a temporary folder, configured and built once,
    then per mutant: restore the previous mutant's file,
    apply this one, build the listed test targets incrementally, run them (--jobs at a time,
    stopping at the first failure).

Before any mutant, the unmutated sources must pass the same executables (else exit 2): a mutant
can only be judged against a suite that passes.

List format (one mutant per block; '#' starts a comment line):

    tests: kernel_lights_test kernel_env_test      # global: the executables to run, in order
    root: kernels                                 # global: `file:` paths are relative to this

    [lambert-min]
    file: brdf.h
    old: return fmax(NoL, 0.0f);
    new: return fmin(NoL, 0.0f);
    why: Lambert's max(0, N·vL) becomes min(0, N·vL)

`old` must occur exactly once in `file` (else the script fails naming the mutant, so the list
cannot rot silently when the code changes); `new` may be empty (the text is deleted). Values are
taken as written after "key:" with surrounding whitespace stripped. A block may carry its own
`tests:` line, which replaces the global one for that mutant.

A block may also carry `killed-by: EXECUTABLE TEST` (written by --update-hints from a run's
kills): that one GoogleTest test runs first, alone. If it fails, the mutant is killed at the cost
of the programs that test builds; if it passes (a stale hint), the executables run as if there
were no hint. So a hint changes only how fast a verdict comes, never the verdict.

Exit status: 0 every mutant killed; 1 some mutant survived; 2 the list is broken (a missing or
ambiguous `old`, a mutant that does not even compile), a test executable is missing, or the
unmutated sources fail.
"""

import argparse
import concurrent.futures
import fnmatch
import io
import os
import re
import shutil
import signal
import subprocess
import sys
import tarfile
import tempfile
import threading
import time

SCRIPT_DIR = os.path.dirname(os.path.abspath(__file__))
REPO_ROOT = os.path.dirname(SCRIPT_DIR)


class ListError(Exception):
    pass


class Mutant:
    def __init__(self, name, line):
        self.name = name
        self.line = line  # where its block starts in the list file
        self.file = None
        self.old = None
        self.new = None
        self.why = ""
        self.tests = None  # None: the list's global tests
        self.killed_by = None  # (executable, GoogleTest name) that killed it last time, or None


def parse_list(path):
    """Returns (global settings dict, [Mutant]) or raises ListError."""
    settings = {"tests": [], "root": "."}
    mutants = []
    current = None
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise ListError(f"{path}: cannot read: {e.strerror}")
    for number, raw in enumerate(lines, 1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        m = re.fullmatch(r"\[([A-Za-z0-9_.+-]+)\]", stripped)
        if m:
            current = Mutant(m.group(1), number)
            mutants.append(current)
            continue
        m = re.match(r"([a-z]+(?:-[a-z]+)?):(.*)$", raw.lstrip())
        if not m:
            raise ListError(f"{path}:{number}: expected '[name]' or 'key: value', got: {raw!r}")
        key, value = m.group(1), m.group(2).strip()
        if current is None:
            if key == "tests":
                settings["tests"] = value.split()
            elif key == "root":
                settings["root"] = value
            else:
                raise ListError(f"{path}:{number}: unknown global key '{key}' (tests, root)")
            continue
        if key not in ("file", "old", "new", "why", "tests", "killed-by"):
            raise ListError(f"{path}:{number}: mutant [{current.name}]: unknown key '{key}' "
                            "(file, old, new, why, tests, killed-by)")
        if key == "tests":
            current.tests = value.split()
        elif key == "killed-by":
            parts = value.split()
            if len(parts) != 2:
                raise ListError(f"{path}:{number}: mutant [{current.name}]: 'killed-by' takes an "
                                f"executable and a test name, got: {value!r}")
            current.killed_by = (parts[0], parts[1])
        else:
            if getattr(current, key) not in (None, "") and key != "why":
                raise ListError(f"{path}:{number}: mutant [{current.name}]: '{key}' given twice")
            setattr(current, key, value)
    seen = set()
    for mu in mutants:
        if mu.name in seen:
            raise ListError(f"{path}:{mu.line}: mutant name [{mu.name}] used twice")
        seen.add(mu.name)
        for key in ("file", "old"):
            if not getattr(mu, key):
                raise ListError(f"{path}:{mu.line}: mutant [{mu.name}] has no '{key}:'")
        if mu.new is None:
            raise ListError(f"{path}:{mu.line}: mutant [{mu.name}] has no 'new:' "
                            "(write 'new:' with nothing after it to delete the text)")
        if mu.new == mu.old:
            raise ListError(f"{path}:{mu.line}: mutant [{mu.name}]: 'new' equals 'old'")
        if mu.killed_by and not any(fnmatch.fnmatchcase(mu.killed_by[0], t)
                                    for t in (mu.tests or settings["tests"])):
            raise ListError(f"{path}:{mu.line}: mutant [{mu.name}]: killed-by names "
                            f"{mu.killed_by[0]}, which is not one of its tests")
    if not settings["tests"]:
        raise ListError(f"{path}: no global 'tests:' line naming the executables to run")
    return settings, mutants


def check_mutants(mutants, root, list_path):
    """Every `old` must occur exactly once in its file; returns the list of problems."""
    problems = []
    for mu in mutants:
        path = os.path.join(root, mu.file)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            problems.append(f"mutant [{mu.name}] ({list_path}:{mu.line}): cannot read "
                            f"{mu.file}: {e.strerror}")
            continue
        n = text.count(mu.old)
        if n != 1:
            where = "does not occur" if n == 0 else f"occurs {n} times"
            problems.append(f"mutant [{mu.name}] ({list_path}:{mu.line}): its 'old' text {where} "
                            f"in {mu.file} (it must occur exactly once): {mu.old!r}")
    return problems


def apply_mutant(mu, root):
    path = os.path.join(root, mu.file)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    assert text.count(mu.old) == 1, mu.name
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace(mu.old, mu.new, 1))


# --- running tests ----------------------------------------------------------------------------

GTEST_ARGS = ["--gtest_fail_fast", "--gtest_brief=1"]
EXCLUDED = []  # GoogleTest filter patterns from --exclude


def gtest_args(only=None):
    """The executable's arguments: fail fast, brief, and a filter of `only` (one test's name,
    or every test) less --exclude's patterns."""
    if not only and not EXCLUDED:
        return list(GTEST_ARGS)
    return GTEST_ARGS + ["--gtest_filter=" + (only or "*")
                         + ("-" + ":".join(EXCLUDED) if EXCLUDED else "")]

_children = set()
_children_lock = threading.Lock()
_stopping = threading.Event()  # set on SIGTERM / Ctrl-C: no new processes
_print_lock = threading.Lock()


def say(text):
    with _print_lock:
        print(text, flush=True)


def run_process(cmd, env, timeout, cwd=None):
    """Runs cmd in its own process group; returns (rc, output, timed_out). rc < 0: a signal."""
    if _stopping.is_set():
        raise KeyboardInterrupt
    proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)
    with _children_lock:
        _children.add(proc)
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out.decode("utf-8", "replace"), False
    except subprocess.TimeoutExpired:
        kill_group(proc)
        out, _ = proc.communicate()
        return proc.returncode, out.decode("utf-8", "replace"), True
    finally:
        with _children_lock:
            _children.discard(proc)


def kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def kill_all_children():
    _stopping.set()
    with _children_lock:
        for proc in list(_children):
            kill_group(proc)


class TestRun:
    """The outcome of one test executable."""

    def __init__(self, exe, rc, output, timed_out, seconds):
        self.exe, self.rc, self.output, self.timed_out, self.seconds = (
            exe, rc, output, timed_out, seconds)

    @property
    def passed(self):
        return self.rc == 0 and not self.timed_out

    @property
    def stillborn(self):
        """The kernels did not compile: the mutant is not a program, so it proves nothing."""
        return not self.passed and "clBuildProgram" in self.output

    def reason(self):
        name = os.path.basename(self.exe)
        if self.timed_out:
            return f"{name}: timed out after {self.seconds:.0f} s"
        if self.rc < 0:
            return f"{name}: killed by signal {-self.rc}"
        m = re.search(r"^\[  FAILED  \] ([^\s,]+)", self.output, re.M)
        if m:
            return f"{name}: {m.group(1)}"
        return f"{name}: exit {self.rc}"

    def tail(self, lines=30):
        return "\n".join(self.output.rstrip().splitlines()[-lines:])


def run_test(exe, env, timeout, only=None):
    start = time.monotonic()
    # --gtest_fail_fast: the first failing test ends the executable (a mutant needs one).
    rc, out, timed_out = run_process([exe] + gtest_args(only), env, timeout)
    return TestRun(exe, rc, out, timed_out, time.monotonic() - start)


def run_tests_sequential(exes, env, timeout):
    """Runs exes in order, stopping at the first that fails; returns the TestRuns."""
    runs = []
    for exe in exes:
        runs.append(run_test(exe, env, timeout))
        if not runs[-1].passed:
            break
    return runs


def run_tests_parallel(exes, env, timeout, jobs):
    """Runs exes `jobs` at a time; on the first failure the others are stopped."""
    if jobs <= 1:
        return run_tests_sequential(exes, env, timeout)
    runs = []
    failed = threading.Event()
    lock = threading.Lock()
    procs = {}

    def one(exe):
        if failed.is_set():
            return
        if _stopping.is_set():
            raise KeyboardInterrupt
        start = time.monotonic()
        proc = subprocess.Popen([exe] + gtest_args(), env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                start_new_session=True)
        with _children_lock:
            _children.add(proc)
        with lock:
            procs[exe] = proc
        timed_out = False
        try:
            out, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            kill_group(proc)
            out, _ = proc.communicate()
            timed_out = True
        finally:
            with _children_lock:
                _children.discard(proc)
        run = TestRun(exe, proc.returncode, out.decode("utf-8", "replace"), timed_out,
                      time.monotonic() - start)
        with lock:
            stopped_by_us = failed.is_set() and not run.passed and not timed_out
            if not stopped_by_us:
                runs.append(run)
            if not run.passed and not failed.is_set():
                failed.set()
                for other, p in procs.items():
                    if other != exe:
                        kill_group(p)

    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        list(pool.map(one, exes))
    order = {exe: i for i, exe in enumerate(exes)}
    runs.sort(key=lambda r: (r.passed, order[r.exe]))  # the failure first
    return runs


def run_hint_first(mu, exes, env, timeout, run_all):
    """The test that killed `mu` last time (its `killed-by:` line), alone, before anything else:
    if it fails, that is the kill, at the cost of the programs that one test builds. If it
    passes (the hint is stale: the test was renamed, or no longer catches this mutant), every
    executable runs as without a hint, so the verdict never depends on the hint. Returns
    (runs, "hit" | "stale" | None)."""
    if mu.killed_by:
        exe = next((e for e in exes if os.path.basename(e) == mu.killed_by[0]), None)
        if exe is not None:
            first = run_test(exe, env, timeout, only=mu.killed_by[1])
            if not first.passed:
                return [first], "hit"
            return run_all(exes), "stale"
    return run_all(exes), None


def resolve_tests(names, tests_dir):
    """Test names (glob patterns allowed) -> executables in tests_dir, in the given order."""
    exes = []
    missing = []
    available = sorted(f for f in os.listdir(tests_dir)
                       if os.path.isfile(os.path.join(tests_dir, f))
                       and os.access(os.path.join(tests_dir, f), os.X_OK)) if os.path.isdir(
                           tests_dir) else []
    for name in names:
        matches = [f for f in available if fnmatch.fnmatchcase(f, name)]
        if not matches:
            missing.append(name)
        for f in matches:
            path = os.path.join(tests_dir, f)
            if path not in exes:
                exes.append(path)
    return exes, missing


def test_targets(names, source_root):
    """Test names (glob patterns allowed) -> CMake target names, from tests/*_test.cpp."""
    sources = sorted(f[:-4] for f in os.listdir(os.path.join(source_root, "tests"))
                     if f.endswith("_test.cpp"))
    targets = []
    for name in names:
        for s in sources:
            if fnmatch.fnmatchcase(s, name) and s not in targets:
                targets.append(s)
    return targets


# --- reporting --------------------------------------------------------------------------------

class Result:
    def __init__(self, mutant, status, detail, seconds, runs, build_seconds=0.0):
        self.mutant, self.status, self.detail = mutant, status, detail
        self.seconds, self.runs, self.build_seconds = seconds, runs, build_seconds
        self.hint = None  # "hit", "stale" or None (no killed-by line)

    def killer(self):
        """(executable, test name) of the kill, when a named test failed; else None."""
        if self.status != "killed":
            return None
        m = re.fullmatch(r"([\w.+-]+): ([^\s:]+\.[^\s]+)", self.detail.splitlines()[0])
        return (m.group(1), m.group(2)) if m else None


def judge(mutant, runs, seconds, build_seconds=0.0):
    failed = [r for r in runs if not r.passed]
    if not failed:
        return Result(mutant, "SURVIVED", "every test passed", seconds, runs, build_seconds)
    first = failed[0]
    if first.stillborn:
        log = [l for l in first.output.splitlines() if l.startswith("error:")] or [first.tail(12)]
        return Result(mutant, "STILLBORN", "the kernels do not compile: " + "\n".join(log[:5]),
                      seconds, runs, build_seconds)
    return Result(mutant, "killed", first.reason(), seconds, runs, build_seconds)


def report_line(i, total, r):
    timing = f"{r.seconds:6.1f} s"
    if r.build_seconds:
        timing = f"{r.build_seconds:5.1f} s build + {r.seconds - r.build_seconds:5.1f} s tests"
    detail = r.detail.splitlines()[0] if r.detail else ""
    if r.hint == "stale":
        detail += "  (its killed-by test passed: stale hint)"
    return f"[{i:>2}/{total}] {r.status:<9} {timing}  {r.mutant.name:<34} {detail}"


def summarize(results, total_seconds):
    killed = [r for r in results if r.status == "killed"]
    survived = [r for r in results if r.status == "SURVIVED"]
    stillborn = [r for r in results if r.status == "STILLBORN"]
    say("")
    say(f"{len(results)} mutants: {len(killed)} killed, {len(survived)} survived"
        + (f", {len(stillborn)} stillborn" if stillborn else "")
        + f"; {total_seconds:.1f} s wall")
    for r in survived:
        say(f"  SURVIVED  {r.mutant.name}: {r.mutant.file}: {r.mutant.why}")
        say(f"            {r.mutant.old!r} -> {r.mutant.new!r}")
    for r in stillborn:
        say(f"  STILLBORN {r.mutant.name}: {r.mutant.file}: does not compile; fix the list")
        say("            " + r.detail.replace("\n", "\n            "))
    hits = sum(1 for r in results if r.hint == "hit")
    stale = [r for r in results if r.hint == "stale" or (r.hint is None and r.killer())]
    if hits or stale:
        say(f"killed-by hints: {hits} killed at the first try; {len(stale)} mutants without a "
            "current hint (run with --update-hints to write them into the list)")
    if stillborn:
        return 2
    return 1 if survived else 0


def write_hints(list_path, results):
    """--update-hints: each mutant that ran gets `killed-by: EXE TEST` from this run's kill (the
    line replaced if it had one, else added after the block's last key), or loses the line if
    no named test killed it."""
    killers = {r.mutant.name: r.killer() for r in results}
    with open(list_path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    out, block, last_key = [], None, None

    def close_block():
        if block in killers and killers[block] and last_key is not None:
            out.insert(last_key + 1, "killed-by: " + " ".join(killers[block]))

    for raw in lines:
        stripped = raw.strip()
        header = re.fullmatch(r"\[([A-Za-z0-9_.+-]+)\]", stripped)
        if header:
            close_block()
            block, last_key = header.group(1), None
        elif block in killers and stripped.startswith("killed-by:"):
            continue  # replaced (or dropped) at the block's end
        out.append(raw)
        if block is not None and not header and re.match(r"[a-z]+(?:-[a-z]+)?:", stripped):
            last_key = len(out) - 1
    close_block()
    tmp = list_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, list_path)
    written = sum(1 for k in killers.values() if k)
    say(f"wrote {written} killed-by hints into {list_path}")


# --- kernel mode ------------------------------------------------------------------------------

def cmake_source_dir(build):
    try:
        with open(os.path.join(build, "CMakeCache.txt"), encoding="utf-8") as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return None


def kernel_env(kernel_dir, scratch):
    env = dict(os.environ)
    env.pop("CLSHADE_TEST_DUMP", None)
    env["CLSHADE_KERNEL_DIR"] = kernel_dir
    env["POCL_CACHE_DIR"] = os.path.join(scratch, "pocl-cache")
    env["CLSHADE_CACHE_DIR"] = os.path.join(scratch, "clshade-cache")
    os.makedirs(env["POCL_CACHE_DIR"], exist_ok=True)
    os.makedirs(env["CLSHADE_CACHE_DIR"], exist_ok=True)
    return env


def run_kernel_mode(args, settings, mutants, list_path):
    build = os.path.abspath(args.build)
    source = cmake_source_dir(build) or REPO_ROOT
    kernels = os.path.join(source, settings["root"])
    if not os.path.isdir(kernels):
        raise ListError(f"{list_path}: root '{settings['root']}' is not a folder under {source}")
    problems = check_mutants(mutants, kernels, list_path)
    if problems:
        raise ListError("\n".join(problems))
    if args.check:
        say(f"{len(mutants)} mutants in {list_path}: every 'old' occurs exactly once")
        return 0

    tests_dir = os.path.join(build, "tests")
    all_names = list(settings["tests"])
    for mu in mutants:
        for t in mu.tests or []:
            if t not in all_names:
                all_names.append(t)
    _, missing = resolve_tests(all_names, tests_dir)
    if missing:
        raise ListError(f"test executables not built in {tests_dir}: {', '.join(missing)} "
                        f"(build first: cmake --build {args.build})")

    scratch_root = tempfile.mkdtemp(prefix="clshade-mutate-")
    try:
        start = time.monotonic()
        # The unmutated kernels, from a copy loaded like the mutants (so the mechanism is proven).
        # The program binaries are keyed by the source text, so the baseline can share the build
        # tree's caches with the test suite: it compiles nothing that ctest has not.
        base = os.path.join(scratch_root, "baseline")
        shutil.copytree(kernels, os.path.join(base, "kernels"))
        env = kernel_env(os.path.join(base, "kernels"), base)
        if os.path.isdir(os.path.join(build, "pocl-cache")):
            env["POCL_CACHE_DIR"] = os.path.join(build, "pocl-cache")
        if os.path.isdir(os.path.join(build, "clshade-cache")):
            env["CLSHADE_CACHE_DIR"] = os.path.join(build, "clshade-cache")
        exes, _ = resolve_tests(all_names, tests_dir)
        runs = run_tests_parallel(exes, env, args.timeout, args.jobs)
        bad = [r for r in runs if not r.passed]
        if bad:
            say(f"error: the UNMUTATED kernels fail {bad[0].reason()}; mutation testing needs a "
                f"suite that passes. Its output ends:\n{bad[0].tail()}")
            return 2
        say(f"baseline: unmutated kernels pass {len(exes)} executables "
            f"({time.monotonic() - start:.1f} s); {len(mutants)} mutants, {args.jobs} at a time")

        results = [None] * len(mutants)
        done = [0]

        def one(index):
            mu = mutants[index]
            t0 = time.monotonic()
            scratch = os.path.join(scratch_root, f"m{index:03d}")
            try:
                shutil.copytree(kernels, os.path.join(scratch, "kernels"))
                apply_mutant(mu, os.path.join(scratch, "kernels"))
                exes_m, _ = resolve_tests(mu.tests or settings["tests"], tests_dir)
                env_m = kernel_env(os.path.join(scratch, "kernels"), scratch)
                runs_m, hint = run_hint_first(
                    mu, exes_m, env_m, args.timeout,
                    lambda exes: run_tests_sequential(exes, env_m, args.timeout))
                r = judge(mu, runs_m, time.monotonic() - t0)
                r.hint = hint
            finally:
                shutil.rmtree(scratch, ignore_errors=True)
            results[index] = r
            with _print_lock:
                done[0] += 1
                print(report_line(done[0], len(mutants), r), flush=True)

        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for f in [pool.submit(one, i) for i in range(len(mutants))]:
                f.result()
        code = summarize(results, time.monotonic() - start)
        if args.update_hints:
            write_hints(list_path, results)
        return code
    finally:
        shutil.rmtree(scratch_root, ignore_errors=True)


# --- rebuild mode -----------------------------------------------------------------------------

def copy_source_tree(src, dst, commit=None):
    if commit:  # the committed tree of `commit`, whatever the working tree holds
        os.makedirs(dst, exist_ok=True)
        archive = subprocess.run(["git", "-C", src, "archive", "--format=tar", commit],
                                 check=True, stdout=subprocess.PIPE).stdout
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            members = [m for m in tar.getmembers() if m.isfile() or m.isdir()]
            try:
                tar.extractall(dst, members=members, filter="data")
            except TypeError:  # Python < 3.11.4: no extraction filters
                tar.extractall(dst, members=members)
            return sum(1 for m in members if m.isfile())
    out = subprocess.run(["git", "-C", src, "ls-files", "-z", "--cached", "--others",
                          "--exclude-standard"], check=True, stdout=subprocess.PIPE).stdout
    count = 0
    for rel in sorted(set(p for p in out.decode("utf-8", "surrogateescape").split("\0") if p)):
        source = os.path.join(src, rel)
        if not os.path.isfile(source) or rel.startswith("build/"):
            continue  # deleted in the working tree, or a submodule / folder
        target = os.path.join(dst, rel)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copy2(source, target)
        count += 1
    return count


def cmake_build(build_dir, targets, jobs, timeout):
    cmd = ["cmake", "--build", build_dir, "-j", str(max(jobs, 1))]
    if targets:
        cmd += ["--target"] + targets
    return run_process(cmd, dict(os.environ), timeout)


def run_rebuild_mode(args, settings, mutants, list_path):
    source = REPO_ROOT
    problems = check_mutants(mutants, os.path.join(source, settings["root"]), list_path)
    if problems:
        raise ListError("\n".join(problems))
    if args.check:
        say(f"{len(mutants)} mutants in {list_path}: every 'old' occurs exactly once")
        return 0

    scratch_root = tempfile.mkdtemp(prefix="clshade-mutate-rebuild-")
    try:
        start = time.monotonic()
        tree = os.path.join(scratch_root, "src")
        n = copy_source_tree(source, tree, args.commit)
        build = os.path.join(tree, "build")
        what = f"the tree of {args.commit}" if args.commit else "the working tree"
        say(f"copied {n} files ({what}) to {tree}; configuring and building (once)")
        problems = check_mutants(mutants, os.path.join(tree, settings["root"]), list_path)
        if problems:
            raise ListError("\n".join(problems))
        rc, out, _ = run_process(["cmake", "-S", tree, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                                  "-DCLSHADE_BUILD_BENCH=OFF"], dict(os.environ), 600)
        if rc != 0:
            say("error: configuring the copy failed:\n" + "\n".join(out.splitlines()[-30:]))
            return 2
        all_names = list(settings["tests"])
        for mu in mutants:
            for t in mu.tests or []:
                if t not in all_names:
                    all_names.append(t)
        targets = test_targets(all_names, tree)
        t0 = time.monotonic()
        rc, out, timed_out = cmake_build(build, targets, args.jobs, 3600)
        if rc != 0:
            say("error: building the unmutated copy failed:\n" + "\n".join(out.splitlines()[-30:]))
            return 2
        say(f"built {len(targets)} test targets in {time.monotonic() - t0:.0f} s")
        tests_dir = os.path.join(build, "tests")
        exes, missing = resolve_tests(all_names, tests_dir)
        if missing:
            raise ListError(f"no test executables match: {', '.join(missing)}")
        env = dict(os.environ)
        for var in ("CLSHADE_KERNEL_DIR", "CLSHADE_TEST_DUMP"):
            env.pop(var, None)
        # The kernels are the same in every mutant: one pair of caches serves the whole run.
        env["POCL_CACHE_DIR"] = os.path.join(build, "pocl-cache")
        env["CLSHADE_CACHE_DIR"] = os.path.join(build, "clshade-cache")
        t0 = time.monotonic()
        runs = run_tests_parallel(exes, env, args.timeout, args.jobs)
        bad = [r for r in runs if not r.passed]
        if bad:
            say(f"error: the UNMUTATED sources fail {bad[0].reason()}. Its output ends:\n"
                + bad[0].tail())
            return 2
        say(f"baseline: unmutated sources pass {len(exes)} executables "
            f"({time.monotonic() - t0:.1f} s)")

        pristine = os.path.join(scratch_root, "pristine")
        results = []
        previous = None
        for i, mu in enumerate(mutants, 1):
            if previous is not None:  # restore the last mutant's file
                shutil.copy2(os.path.join(pristine, previous.file),
                             os.path.join(tree, settings["root"], previous.file))
                # a fresh mtime, so make rebuilds it even where the copy kept the old one
                os.utime(os.path.join(tree, settings["root"], previous.file))
            saved = os.path.join(pristine, mu.file)
            os.makedirs(os.path.dirname(saved), exist_ok=True)
            if not os.path.exists(saved):
                shutil.copy2(os.path.join(tree, settings["root"], mu.file), saved)
            apply_mutant(mu, os.path.join(tree, settings["root"]))
            previous = mu
            t0 = time.monotonic()
            mu_targets = test_targets(mu.tests or settings["tests"], tree)
            rc, out, timed_out = cmake_build(build, mu_targets, args.jobs, 1800)
            build_s = time.monotonic() - t0
            if rc != 0:
                r = Result(mu, "STILLBORN", "does not build:\n" + "\n".join(
                    l for l in out.splitlines() if "error" in l)[:2000], build_s, [], build_s)
            else:
                exes_m, _ = resolve_tests(mu.tests or settings["tests"], tests_dir)
                runs_m, hint = run_hint_first(
                    mu, exes_m, env, args.timeout,
                    lambda exes: run_tests_parallel(exes, env, args.timeout, args.jobs))
                r = judge(mu, runs_m, time.monotonic() - t0, build_s)
                r.hint = hint
            results.append(r)
            say(report_line(i, len(mutants), r))
        if previous is not None:
            shutil.copy2(os.path.join(pristine, previous.file),
                         os.path.join(tree, settings["root"], previous.file))
        code = summarize(results, time.monotonic() - start)
        if args.update_hints:
            write_hints(list_path, results)
        return code
    finally:
        if args.keep:
            say(f"kept {scratch_root}")
        else:
            shutil.rmtree(scratch_root, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(
        description="Mutation testing: apply each mutant of a list, run the tests, report the "
                    "survivors (docs/testing.md).")
    parser.add_argument("--list", help="mutant list (default scripts/mutants/kernels.txt, or "
                        "scripts/mutants/host.txt with --rebuild)")
    parser.add_argument("--build", default="build", help="build folder with the test "
                        "executables (kernel mode; default: build)")
    parser.add_argument("--only", action="append", default=[], metavar="NAME",
                        help="run only the mutants whose name matches NAME (a glob; repeatable)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="mutants run at once (kernel mode), or build jobs and test "
                        "executables at once (--rebuild); default: the CPU count")
    parser.add_argument("--rebuild", action="store_true", help="C++ mutants: copy the source "
                        "tree, build it, rebuild per mutant")
    parser.add_argument("--timeout", type=float, default=300,
                        help="seconds one test executable may run (a hang is a kill)")
    parser.add_argument("--check", action="store_true",
                        help="only check that every mutant's 'old' text occurs exactly once")
    parser.add_argument("--keep", action="store_true", help="--rebuild: keep the temporary tree")
    parser.add_argument("--update-hints", action="store_true",
                        help="write each mutant's killing test into the list as 'killed-by:', "
                        "so the next run tries that test first")
    parser.add_argument("--commit", metavar="REV", help="--rebuild: mutate the committed tree of "
                        "REV (e.g. HEAD) instead of the working tree (others' unfinished edits)")
    parser.add_argument("--exclude", action="append", default=[], metavar="TEST",
                        help="leave out the GoogleTest tests matching TEST (a gtest filter "
                        "pattern, e.g. 'MtlErrors.*'; repeatable): a known failure elsewhere")
    args = parser.parse_args()
    args.jobs = max(1, args.jobs)
    if args.exclude:
        EXCLUDED.extend(args.exclude)
    default = "host.txt" if args.rebuild else "kernels.txt"
    list_path = args.list or os.path.join(SCRIPT_DIR, "mutants", default)

    def interrupted(signum, frame):
        kill_all_children()
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, interrupted)
    try:
        settings, mutants = parse_list(list_path)
        if args.only:
            mutants = [m for m in mutants if any(fnmatch.fnmatchcase(m.name, p) for p in args.only)]
            if not mutants:
                raise ListError(f"no mutant in {list_path} matches --only {' '.join(args.only)}")
        if args.rebuild:
            return run_rebuild_mode(args, settings, mutants, list_path)
        return run_kernel_mode(args, settings, mutants, list_path)
    except ListError as e:
        print(f"mutate.py: {e}", file=sys.stderr, flush=True)
        return 2
    except KeyboardInterrupt:
        kill_all_children()
        print("mutate.py: interrupted", file=sys.stderr, flush=True)
        return 130


if __name__ == "__main__":
    sys.exit(main())
