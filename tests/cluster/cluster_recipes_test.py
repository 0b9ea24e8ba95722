#!/usr/bin/env python3
"""The cluster recipes of docs/batch.md, run for real (issue 10, item 5).

slurm:    starts a one-node Slurm cluster on this machine (munged, slurmctld and slurmd from
          Debian's munge and slurm-wlm, as root, on 127.0.0.1 only, every file in a temporary
          folder), submits examples/batch/slurm-array.sbatch as a 4-task array over a manifest
          of the examples, cancels one array task in the middle of its shard (scancel), checks
          that the cancelled task stopped cleanly, resubmits the same array, and checks that
          every output exists exactly once and has the bytes `clshade render` writes for it.
parallel: runs the GNU parallel one-machine recipe (4 shards) over the same manifest and checks
          the same.

Usage: cluster_recipes_test.py slurm|parallel --clshade BUILD/clshade --source SOURCE_DIR
Exit 0: passed; 77: skipped (not root, a package missing), with the reason; 1: failed.
The daemons are stopped at the end whatever happens (and if the test itself is killed with
SIGTERM, as ctest does at its timeout).
"""
import argparse
import filecmp
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
CAMERA_KEYS = [  # the orbit of examples/batch/orbit.json and eight more keys
    ([5.5, 2.5, 4.5], [0, 0.7, 0]),
    ([0.5, 3.0, 6.5], [0, 0.7, 0]),
    ([-5, 2.0, 4.5], [0, 0.5, 0]),
    ([-2, 1.2, 3.0], [0.5, 0.6, 0]),
    ([2, 4.0, -5.0], [0, 0.5, 0]),
    ([6, 1.0, -1.0], [0, 0.7, 0]),
    ([1, 2.0, 5.0], [0, 0.3, 0]),
    ([-4, 3.0, -3.0], [0, 0.6, 0]),
    ([4, 2.5, 4.0], [0, 0.7, 0]),
    ([0, 5.0, 2.0], [0, 0.5, 0]),
    ([-6, 1.5, 0.5], [0, 0.7, 0]),
    ([3, 1.8, -4.0], [0, 0.6, 0]),
]
SHARDS = 4
# Big enough that a shard's frames outlast scancel's delivery on a fast idle machine (at 400 × 300
# task 1 finished its four outputs in 0.55 s, before the cancel reached it).
FRAME_W, FRAME_H = 1600, 1200


class Skip(Exception):
    pass


def log(*a):
    print("cluster_recipes_test:", *a, flush=True)


def run(cmd, timeout=60, check=True, env=None, cwd=None):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, cwd=cwd)
    if check and r.returncode != 0:
        raise AssertionError("%s exited %d\nstdout: %s\nstderr: %s" %
                             (" ".join(cmd), r.returncode, r.stdout, r.stderr))
    return r


def wait_for(what, predicate, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = predicate()
        if v:
            return v
        time.sleep(0.2)
    raise AssertionError("timed out after %g s waiting for %s" % (timeout, what))


# ---- the manifest and what every output must be ---------------------------------------------

def write_manifest(work, source, keys_used):
    """A manifest of the examples: the two still jobs of examples/batch/orbit.json and a camera
    path of showroom (orbit.json's keys and eight more) with one frame on each key (a frame at a key's t is exactly that key's
    camera, docs/batch.md), so that every output has a `clshade render` twin."""
    ex = os.path.join(source, "examples")
    keys = [{"t": i, "position": p, "look_at": l}
            for i, (p, l) in enumerate(CAMERA_KEYS[:keys_used])]
    manifest = {"jobs": [
        {"scene": os.path.join(ex, "lecture_spheres.json"), "output": "spheres.png",
         "width": 640, "height": 200},
        {"scene": os.path.join(ex, "lecture_spheres_phong.json"), "output": "spheres_phong.png",
         "width": 640, "height": 200},
        {"scene": os.path.join(ex, "showroom.json"), "output": "orbit/orbit_####.png",
         "width": FRAME_W, "height": FRAME_H,
         "frames": {"count": len(keys), "camera_path": keys}},
    ]}
    path = os.path.join(work, "manifest.json")
    with open(path, "w") as f:
        json.dump(manifest, f, indent=1)
    return path


def expected_outputs(keys_used):
    names = ["spheres.png", "spheres_phong.png"]
    names += ["orbit/orbit_%04d.png" % i for i in range(keys_used)]
    return names  # in manifest order: index i is shard i % SHARDS


def render_twins(clshade, source, work, keys_used):
    """`clshade render` of every output, into work/twins, two at a time."""
    ex = os.path.join(source, "examples")
    twins = os.path.join(work, "twins")
    os.makedirs(os.path.join(twins, "orbit"))
    commands = []
    for scene, name in (("lecture_spheres.json", "spheres.png"),
                        ("lecture_spheres_phong.json", "spheres_phong.png")):
        commands.append([clshade, "render", os.path.join(ex, scene), "-o",
                         os.path.join(twins, name), "--width", "640", "--height", "200"])
    with open(os.path.join(ex, "showroom.json")) as f:
        showroom = json.load(f)
    for m in showroom.get("meshes", []):  # the copy lives elsewhere: absolute asset paths
        m["obj"] = os.path.join(ex, m["obj"])
    for light in showroom.get("lights", []):
        if "image" in light:
            light["image"] = os.path.join(ex, light["image"])
    for i, (pos, look) in enumerate(CAMERA_KEYS[:keys_used]):
        showroom["camera"].update({"position": pos, "look_at": look,
                                   "width": FRAME_W, "height": FRAME_H})
        scene = os.path.join(work, "showroom_key%d.json" % i)
        with open(scene, "w") as f:
            json.dump(showroom, f)
        commands.append([clshade, "render", scene, "-o",
                         os.path.join(twins, "orbit/orbit_%04d.png" % i)])
    running = []
    for cmd in commands + [None, None]:
        if cmd is not None:
            running.append((cmd, subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                                                  stderr=subprocess.PIPE, text=True)))
        if len(running) == 2 or (cmd is None and running):
            c, p = running.pop(0)
            _, err = p.communicate(timeout=120)
            assert p.returncode == 0, "%s exited %d: %s" % (" ".join(c), p.returncode, err)
    return twins


def check_outputs(out, twins, extra_allowed, keys_used):
    """Every output exists exactly once, nothing else is there (no temporary, no stray file),
    and each has the bytes of its render twin."""
    found = []
    for root, dirs, files in os.walk(out):
        for name in files:
            found.append(os.path.relpath(os.path.join(root, name), out))
    want = expected_outputs(keys_used)
    images = sorted(f for f in found if not re.fullmatch(extra_allowed, f))
    assert images == sorted(want), "outputs: %s, expected %s" % (images, sorted(want))
    for name in want:
        assert filecmp.cmp(os.path.join(out, name), os.path.join(twins, name), shallow=False), \
            "%s differs from clshade render of the same frame" % name


# ---- a one-node Slurm cluster ---------------------------------------------------------------

def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """munged + slurmctld + slurmd in `root`, stopped by stop() whatever state they are in."""

    def __init__(self, root):
        self.root = root
        self.procs = []
        self.conf = os.path.join(root, "slurm.conf")
        self.env = dict(os.environ, SLURM_CONF=self.conf)

    def start(self):
        r = self.root
        node = socket.gethostname().split(".")[0]
        for d in ("munge", "state", "spool", "log"):
            os.makedirs(os.path.join(r, d), mode=0o700)
        key = os.path.join(r, "munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        sock = os.path.join(r, "munge", "munge.socket")
        self.spawn(["munged", "--foreground", "--force", "--key-file=" + key, "--socket=" + sock,
                    "--pid-file=" + os.path.join(r, "munge", "munged.pid"),
                    "--seed-file=" + os.path.join(r, "munge", "munged.seed"),
                    "--log-file=" + os.path.join(r, "log", "munged.log")], "munged")
        wait_for("munged's socket", lambda: os.path.exists(sock), 15)
        ctld_port, d_port = free_port(), free_port()
        with open(self.conf, "w") as f:
            f.write("""# written by tests/cluster/cluster_recipes_test.py: one node, localhost only
ClusterName=clshade-test
SlurmctldHost={node}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={sock}
SlurmUser=root
SlurmdUser=root
StateSaveLocation={r}/state
SlurmdSpoolDir={r}/spool
SlurmctldPidFile={r}/slurmctld.pid
SlurmdPidFile={r}/slurmd.pid
SlurmctldLogFile={r}/log/slurmctld.log
SlurmdLogFile={r}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
KillWait=10
MinJobAge=300
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
NodeName={node} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=clshade Nodes={node} Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
""".format(**locals()))
        self.spawn(["slurmctld", "-D", "-i", "-f", self.conf], "slurmctld")
        self.spawn(["slurmd", "-D", "-f", self.conf, "-N", node], "slurmd")

        def idle():
            s = run(["sinfo", "-h", "-o", "%T"], check=False, env=self.env, timeout=10)
            return s.returncode == 0 and s.stdout.strip() in ("idle", "mixed")
        wait_for("the node to be idle (sinfo)", idle, 30)

    def spawn(self, cmd, name):
        out = open(os.path.join(self.root, "log", name + ".out"), "w")
        p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=self.env,
                             start_new_session=True)
        self.procs.append((name, p))
        time.sleep(0.3)
        if p.poll() is not None:
            raise AssertionError("%s exited at once (%d): %s" % (name, p.returncode,
                                                                 self.log(name)))

    def log(self, name):
        text = ""
        for f in (name + ".out", name + ".log"):
            p = os.path.join(self.root, "log", f)
            if os.path.exists(p):
                with open(p, errors="replace") as fh:
                    text += fh.read()[-3000:]
        return text

    def stop(self):
        # Jobs first (their clshade processes are slurmstepd's children), then the daemons,
        # newest first; each in its own session, so the whole group goes.
        if any(p.poll() is None for n, p in self.procs if n == "slurmctld"):
            run(["scancel", "--full", "-u", "root"], check=False, env=self.env, timeout=10)
        for name, p in reversed(self.procs):
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for name, p in reversed(self.procs):
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)
        # Any step daemon or task left behind (slurmstepd runs outside slurmd's group).
        for pid in pids_under(self.root):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def pids_under(root):
    """Processes whose command line names `root` (slurmstepd and the tasks it runs)."""
    pids = []
    for d in os.listdir("/proc"):
        if not d.isdigit() or int(d) == os.getpid():
            continue
        try:
            with open("/proc/%s/cmdline" % d, "rb") as f:
                cmd = f.read().decode(errors="replace")
            with open("/proc/%s/environ" % d, "rb") as f:
                envs = f.read().decode(errors="replace")
        except OSError:
            continue
        if root in cmd or root in envs:
            pids.append(int(d))
    return pids


def array_tasks(cluster, job):
    """{task id: state} of a job array still known to slurmctld."""
    r = run(["squeue", "-h", "-r", "-j", job, "-o", "%K %T"], check=False, env=cluster.env,
            timeout=10)
    tasks = {}
    for line in r.stdout.split("\n"):
        parts = line.split()
        if len(parts) == 2 and parts[0].isdigit():
            tasks[int(parts[0])] = parts[1]
    return tasks


def submit(cluster, script, manifest, out, logs, path_dir):
    env = dict(cluster.env, MANIFEST=manifest, OUT=out,
               PATH=path_dir + os.pathsep + os.environ.get("PATH", ""))
    # The recipe as docs/batch.md gives it; only the array's size and the CPUs a task asks for
    # are overridden on the command line (this node has 2 CPUs, not 16).
    r = run(["sbatch", "--parsable", "--array=0-%d" % (SHARDS - 1), "--cpus-per-task=1",
             "--output=" + os.path.join(logs, "task-%A_%a.out"), script], env=env, timeout=20)
    return r.stdout.strip().split(";")[0]


def slurm_test(args):
    if os.geteuid() != 0:
        raise Skip("needs root: the test starts munged, slurmctld and slurmd itself")
    for tool in ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo"):
        if shutil.which(tool) is None:
            raise Skip("%s not installed (Debian packages munge and slurm-wlm; scripts/setup.sh)"
                       % tool)
    root = tempfile.mkdtemp(prefix="clshade-slurm-")
    cluster = Cluster(os.path.join(root, "cluster"))
    os.makedirs(cluster.root)
    work = os.path.join(root, "work")
    os.makedirs(work)
    out = os.path.join(root, "out")
    logs = os.path.join(root, "logs")
    os.makedirs(logs)
    bindir = os.path.join(root, "bin")  # `clshade` on PATH, as the recipe calls it
    os.makedirs(bindir)
    os.symlink(os.path.abspath(args.clshade), os.path.join(bindir, "clshade"))
    script = os.path.join(args.source, "examples", "batch", "slurm-array.sbatch")
    with open(script) as f:
        recipe = f.read()
    with open(os.path.join(args.source, "docs", "batch.md")) as f:
        assert "```bash\n" + recipe + "```" in f.read(), \
            "docs/batch.md no longer shows examples/batch/slurm-array.sbatch as it is"
    ok = False
    try:
        keys = len(CAMERA_KEYS)  # 14 outputs: task 1 has 4, so a cancel lands in the middle
        manifest = write_manifest(work, args.source, keys)
        twins = render_twins(args.clshade, args.source, work, keys)
        cluster.start()

        # 1. The array; cancel task 1 once its shard has written its first output.
        job = submit(cluster, script, manifest, out, logs, bindir)
        names = expected_outputs(keys)
        shard1 = [n for i, n in enumerate(names) if i % SHARDS == 1]
        wait_for("task 1's first output", lambda: os.path.exists(os.path.join(out, shard1[0])),
                 90)
        run(["scancel", "%s_1" % job], env=cluster.env, timeout=10)
        wait_for("the first array to end", lambda: not array_tasks(cluster, job), 120)
        written = [n for n in shard1 if os.path.exists(os.path.join(out, n))]
        assert len(written) < len(shard1), \
            "task 1 finished before the cancel reached it: %s" % written
        with open(os.path.join(out, "batch-report.shard-1-of-%d.json" % SHARDS)) as f:
            report = json.load(f)
        assert report["summary"]["interrupted"] == "SIGTERM", report["summary"]
        assert report["summary"]["not_done"] == len(shard1) - len(written), report["summary"]
        with open(os.path.join(logs, "task-%s_1.out" % job), errors="replace") as f:
            task_log = f.read()
        assert "batch interrupted by SIGTERM" in task_log, task_log
        log("cancelled task 1 after %d of its %d outputs" % (len(written), len(shard1)))

        # 2. Resubmit the same array: what exists is skipped, task 1's rest is rendered.
        job2 = submit(cluster, script, manifest, out, logs, bindir)
        wait_for("the second array to end", lambda: not array_tasks(cluster, job2), 120)
        for t in range(SHARDS):
            with open(os.path.join(out, "batch-report.shard-%d-of-%d.json" % (t, SHARDS))) as f:
                s = json.load(f)["summary"]
            assert s["failed"] == 0 and s["interrupted"] is None, (t, s)
            if t == 1:
                assert s["skipped"] == len(written) and s["ok"] == len(shard1) - len(written), s
            else:
                assert s["ok"] == 0 and s["skipped"] == s["outputs"], (t, s)
        check_outputs(out, twins, r"batch-report\.shard-\d+-of-\d+\.json", keys)
        log("slurm: %d outputs, each once and identical to clshade render" % len(names))
        ok = True
    finally:
        cluster.stop()
        end = time.monotonic() + 10  # SIGKILLed step daemons take a moment to go
        while pids_under(root) and time.monotonic() < end:
            time.sleep(0.2)
        left = pids_under(root)
        if not ok:
            for name in ("slurmctld", "slurmd", "munged"):
                sys.stderr.write("---- %s log ----\n%s\n" % (name, cluster.log(name)))
            for f in sorted(os.listdir(logs)) if os.path.isdir(logs) else []:
                with open(os.path.join(logs, f), errors="replace") as fh:
                    sys.stderr.write("---- %s ----\n%s\n" % (f, fh.read()[-2000:]))
        shutil.rmtree(root, ignore_errors=True)
        assert not left, "processes left behind: %s" % left


def parallel_test(args):
    if shutil.which("parallel") is None:
        raise Skip("GNU parallel not installed (Debian package parallel; scripts/setup.sh)")
    root = tempfile.mkdtemp(prefix="clshade-parallel-")
    try:
        work = os.path.join(root, "work")
        os.makedirs(work)
        keys = 4  # 6 outputs over 4 shards
        write_manifest(work, args.source, keys)
        twins = render_twins(args.clshade, args.source, work, keys)
        bindir = os.path.join(root, "bin")
        os.makedirs(bindir)
        os.symlink(os.path.abspath(args.clshade), os.path.join(bindir, "clshade"))
        env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""),
                   HOME=root)  # parallel keeps its state (the citation notice) under $HOME
        # The recipe of docs/batch.md, word for word, in the folder that holds manifest.json.
        recipe = ("parallel -j4 clshade batch manifest.json -o out --shard {}/4 "
                  "--skip-existing --quiet ::: 0 1 2 3")
        docs = open(os.path.join(args.source, "docs", "batch.md")).read()
        assert recipe in docs, "docs/batch.md no longer holds the recipe this test runs"
        r = subprocess.run(["bash", "-c", recipe], cwd=work, env=env, capture_output=True,
                           text=True, timeout=180)
        assert r.returncode == 0, "parallel exited %d: %s" % (r.returncode, r.stderr)
        check_outputs(os.path.join(work, "out"), twins, r"batch-report\.shard-\d+-of-4\.json",
                      keys)
        # Run again: every shard skips everything, and parallel's status is still 0.
        r = subprocess.run(["bash", "-c", recipe + " && echo all done"], cwd=work, env=env,
                           capture_output=True, text=True, timeout=180)
        assert r.returncode == 0 and "all done" in r.stdout, r.stderr
        for t in range(4):
            with open(os.path.join(work, "out", "batch-report.shard-%d-of-4.json" % t)) as f:
                s = json.load(f)["summary"]
            assert s["skipped"] == s["outputs"] and s["ok"] == 0, (t, s)
        log("parallel: %d outputs, each once and identical to clshade render"
            % len(expected_outputs(keys)))
    finally:
        shutil.rmtree(root, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("which", choices=["slurm", "parallel"])
    ap.add_argument("--clshade", required=True)
    ap.add_argument("--source", required=True)
    args = ap.parse_args()
    args.source = os.path.abspath(args.source)
    args.clshade = os.path.abspath(args.clshade)
    # ctest's timeout sends SIGTERM: turn it into an exception so that `finally` stops daemons.
    signal.signal(signal.SIGTERM, lambda s, f: (_ for _ in ()).throw(KeyboardInterrupt()))
    try:
        (slurm_test if args.which == "slurm" else parallel_test)(args)
    except Skip as s:
        print("SKIPPED:", s, flush=True)
        return SKIP
    except (AssertionError, subprocess.TimeoutExpired, KeyboardInterrupt) as e:
        print("FAILED:", e, flush=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
