#!/usr/bin/env python3
"""The default and the profile-guided build of `crumble` on the same runs: the same states?

    pgo/compare.py DEFAULT PGO                  each check run once with both; exit 1 if a
                                                final state differs
    pgo/compare.py DEFAULT PGO --report FILE    the timed runs instead, and `crumble bench
                                                pile`, in rounds with the builds taking
                                                turns, into a Markdown report

Each run is `crumble run SCENE --steps N --threads T --out DIR`; its summary.json gives the
wall-clock time and the hash of the final state. pgo/build.sh calls it.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# (scene, steps, threads): short runs, every kind of step the training covers and one it does not.
CHECKS = [
    ("pile", 3000, 1),
    ("paper-b-small", 6000, 2),
    ("paper-b", 2000, 2),
    ("crush-single", 1500, 1),
]

# (scene, steps or None for the scene's own end, threads): the paper's test A is not in the
# training (only at a fifth of the size); the pile settling and test B, on one and two threads,
# are.
TIMED = [
    ("pile", None, 1),
    ("paper-a", 8000, 1),
    ("paper-b", 14000, 1),
    ("paper-b", 14000, 2),
]

ROUNDS = 4


def training_runs():
    """The training runs of pgo/training.txt, as (name, arguments of `crumble run`)."""
    runs = []
    for line in (ROOT / "pgo" / "training.txt").read_text(encoding="utf-8").splitlines():
        if line.strip() and not line.startswith("#"):
            name, args = line.split(None, 1)
            runs.append((name, args.strip()))
    return runs


def crumble(command):
    """Runs a `crumble` command line, its output discarded; stops the script, with the
    command's own error, if it fails."""
    try:
        status = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    except OSError as error:
        sys.exit(f"error: `{' '.join(command)}` did not start: {error}")
    if status.returncode != 0:
        sys.exit(f"error: `{' '.join(command)}` failed: {status.stderr.decode().strip()}")


def run(binary, scene, steps, threads, folder):
    """One run of `binary` (`steps` None: to the scene's own end): (wall-clock seconds, state
    hash, steps run), from its summary.json."""
    out = Path(folder) / f"{Path(binary).parent.name}-{scene}-{threads}"
    command = [binary, "run", scene, "--threads", str(threads)]
    if steps is not None:
        command += ["--steps", str(steps)]
    crumble(command + ["--out", str(out)])
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return summary["wall_clock_seconds"], summary["state_hash"], summary["steps_run"]


def check(builds, folder):
    """Runs CHECKS once with each build; the runs whose states differ."""
    differing = []
    for scene, steps, threads in CHECKS:
        hashes = [run(binary, scene, steps, threads, folder)[1] for binary in builds]
        same = hashes[0] == hashes[1]
        print(f"{scene}, {steps} steps, {threads} thread(s): {' and '.join(hashes)}"
              f"{'' if same else ' DIFFER'}")
        if not same:
            differing.append(scene)
    return differing


def timed(builds, folder):
    """TIMED in ROUNDS rounds, the builds taking turns in each: per run, the fastest seconds of
    each build and whether every round of both ended in the same state."""
    rows = []
    for scene, steps, threads in TIMED:
        fastest = [float("inf"), float("inf")]
        ends = set()
        for _ in range(ROUNDS):
            for k, binary in enumerate(builds):
                seconds, state, steps_run = run(binary, scene, steps, threads, folder)
                fastest[k] = min(fastest[k], seconds)
                ends.add((state, steps_run))
        (_, steps_run), *_ = ends
        rows.append((scene, steps, steps_run, threads, fastest, len(ends) == 1))
        print(f"{scene}, {steps_run} steps, {threads} thread(s): {fastest[0]:.2f} s and "
              f"{fastest[1]:.2f} s, {fastest[0] / fastest[1]:.2f}x")
    return rows


def settled_pile(binary, folder):
    """`crumble bench pile` of `binary` (its defaults: 1,500 polygons, 2,000 steps timed in its
    own rounds): µs per step on each thread count it timed, as {threads: µs}."""
    out = Path(folder) / f"{Path(binary).parent.name}-bench-pile.md"
    command = [binary, "bench", "pile", "--report", str(out)]
    crumble(command)
    text = out.read_text(encoding="utf-8")
    found = re.findall(r"^- (\d+) threads?: ([0-9.]+) µs/step", text, re.MULTILINE)
    if not found:
        sys.exit(f"error: no µs/step line in the report of `{' '.join(command)}`")
    return {int(threads): float(micros) for threads, micros in found}


def benched(builds, folder):
    """`crumble bench pile` of each build, ROUNDS times taking turns: per thread count, the
    fastest µs/step of each build."""
    fastest = {}
    for _ in range(ROUNDS):
        for k, binary in enumerate(builds):
            for threads, micros in settled_pile(binary, folder).items():
                best = fastest.setdefault(threads, [float("inf"), float("inf")])
                best[k] = min(best[k], micros)
    for threads, (default, guided) in sorted(fastest.items()):
        print(f"bench pile, {threads} thread(s): {default:.1f} and {guided:.1f} µs/step, "
              f"{default / guided:.2f}x")
    return sorted(fastest.items())


def load_average():
    """The 1, 5 and 15 minute load averages of /proc/loadavg, or None."""
    try:
        return Path("/proc/loadavg").read_text(encoding="utf-8").split()[:3]
    except OSError:
        return None


def report(rows, pile, path):
    """Writes the report of the timed runs and of the settled pile to `path`."""
    trained_scenes = {args.split()[0] for _, args in training_runs()}
    lines = [
        "# The profile-guided build",
        "",
        f"Written by `pgo/build.sh --report {path}`. It builds `target/pgo/crumble` (the "
        "command line and threads, no viewer) with the branch and call counts of a training "
        "run of an instrumented build, then times it and the default build "
        "(`cargo build --release`) on the runs below, in "
        f"{ROUNDS} rounds with the two builds taking turns (the fastest round of each is shown).",
        "",
        "## The runs",
        "",
        "| run | threads | steps | in the training | default build, s | profile-guided, s "
        "| µs/step, default | µs/step, profile-guided | speed-up | same final state |",
        "|---|---:|---:|---|---:|---:|---:|---:|---:|---|",
    ]
    for scene, steps, steps_run, threads, (default, guided), same in rows:
        asked = "" if steps is None else f" --steps {steps}"
        lines.append(
            f"| `crumble run {scene}{asked}` | {threads} | {steps_run} | "
            f"{'yes' if scene in trained_scenes else 'no'} | {default:.2f} | {guided:.2f} | "
            f"{default * 1e6 / steps_run:.1f} | {guided * 1e6 / steps_run:.1f} | "
            f"{default / guided:.2f}× | {'yes' if same else '**no**'} |"
        )
    speedups = [default / guided for *_, (default, guided), _ in rows]
    lines += [
        "",
        f"On these runs the profile-guided build took from {1 / max(speedups):.2f} to "
        f"{1 / min(speedups):.2f} "
        "of the default build's time. Every round of both builds ended each run in the same "
        "state."
        if all(same for *_, same in rows)
        else "Some runs ended in different states (the table's last column): the builds "
        "disagree, and the profile-guided one must not be used.",
        "",
        "## The settled pile of `crumble bench pile`",
        "",
        "`crumble bench pile` (1,500 polygons settled in a box, then 2,000 steps timed in its own "
        "rounds, docs/benchmarks.md) run by each build in turn, "
        f"{ROUNDS} times: the fastest µs/step of each build on each thread count.",
        "",
        "| threads | default build, µs/step | profile-guided, µs/step | speed-up |",
        "|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {threads} | {default:.1f} | {guided:.1f} | {default / guided:.2f}× |"
        for threads, (default, guided) in pile
    ]
    lines += [
        "",
        "## The training",
        "",
        "`crumble run` of the instrumented build (`pgo/training.txt`):",
        "",
    ]
    lines += [f"- {name}: `crumble run {args}`" for name, args in training_runs()]
    averages = load_average()
    lines += [
        "",
        f"Machine: {os.cpu_count()} cores"
        + (
            f", load average {averages[0]} (1 min), {averages[1]} (5 min), {averages[2]} "
            "(15 min) from `/proc/loadavg` as the report was written"
            if averages
            else ""
        )
        + ".",
        "",
    ]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("default", help="the default build's crumble")
    parser.add_argument("guided", help="the profile-guided build's crumble")
    parser.add_argument("--report", help="time the builds into this Markdown file")
    args = parser.parse_args()
    builds = [str(Path(args.default).resolve()), str(Path(args.guided).resolve())]
    with tempfile.TemporaryDirectory(prefix="crumble-pgo-") as folder:
        if args.report:
            rows = timed(builds, folder)
            pile = benched(builds, folder)
            report(rows, pile, args.report)
            return 0 if all(same for *_, same in rows) else 1
        differing = check(builds, folder)
    if differing:
        print(f"error: the builds end in different states: {', '.join(differing)}",
              file=sys.stderr)
        return 1
    print("the two builds end every check run in the same state")
    return 0


if __name__ == "__main__":
    sys.exit(main())
