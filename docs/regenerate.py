#!/usr/bin/env python3
"""Regenerate the reports in docs/ by the commands that wrote them.

Each generated report names its own commands in its preamble (the lines before its first
section, table or list): "Written by `A`", or
"Written by `A`, `B`, then `C`" for a report built in steps, or "this report written by `A`".
That sentence is the one source of how to regenerate it; this script reads it, so a report
whose command changes needs nothing changed here.

    docs/regenerate.py --list                 every report and its commands
    docs/regenerate.py stability mode-study   regenerate these (file names, .md optional)
    docs/regenerate.py --all                  regenerate every report (hours: see --list)

The release build is made first, and target/release is put on PATH (some commands call
`crumble` itself). Each command runs with bash from the repository's root, one after the other
so that no report's timings share the machine with another's run; its output goes to
target/regenerate/<report>.log. A report whose command fails is named at the end, and the
script exits with status 1. A command given `--state DIR` (the calibrations) resumes from what
DIR holds, whatever code ran it: the script names such a folder before it runs, to be deleted
for a fresh run after the engine changed. What changed is then `git diff docs/`: the figures a report
computes from a deterministic run (every one but its timings) come back bit for bit unless
the engine's arithmetic changed.
"""

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
LOGS = ROOT / "target" / "regenerate"

# "written by" and the backticked commands after it, joined by ", ", " then " or " and ".
SENTENCE = re.compile(r"written by ((?:`[^`]+`(?:,? then |,? and |, )?)+)", re.IGNORECASE)
COMMAND = re.compile(r"`([^`]+)`")


def preamble(text):
    """The lines of a report before its first section, table or list."""
    lines = []
    for line in text.splitlines()[1:]:
        if line.startswith(("#", "|", "- ")):
            break
        lines.append(line)
    return " ".join(lines)


def commands_of(text):
    """The commands the first sentence of the report `text`'s preamble naming them lists."""
    found = SENTENCE.search(preamble(text))
    return COMMAND.findall(found.group(1)) if found else []


def reports():
    """Every report in docs/ that names its commands, as (name, commands), by name."""
    listed = []
    for path in sorted(DOCS.glob("*.md")):
        commands = commands_of(path.read_text(encoding="utf-8"))
        if commands:
            listed.append((path.stem, commands))
    return listed


def kept_states(commands):
    """The `--state` folders of `commands` that exist already (they will be resumed from)."""
    folders = re.findall(r"--state\s+(\S+)", " ".join(commands))
    return [folder for folder in folders if (ROOT / folder).exists()]


def regenerate(name, commands, env):
    """Runs the report's commands in turn; returns (whether all succeeded, seconds taken)."""
    LOGS.mkdir(parents=True, exist_ok=True)
    log_path = LOGS / f"{name}.log"
    start = time.monotonic()
    with open(log_path, "w", encoding="utf-8") as log:
        for command in commands:
            log.write(f"$ {command}\n")
            log.flush()
            status = subprocess.run(
                ["bash", "-c", command], cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT
            ).returncode
            if status != 0:
                log.write(f"exit status {status}\n")
                return False, time.monotonic() - start
    return True, time.monotonic() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reports", nargs="*", help="report names (stability, mode-study.md, …)")
    parser.add_argument("--list", action="store_true", help="list every report and its commands")
    parser.add_argument("--all", action="store_true", help="regenerate every report")
    args = parser.parse_args()

    known = reports()
    if args.list:
        for name, commands in known:
            print(f"{name}.md")
            for command in commands:
                print(f"    {command}")
        return 0
    by_name = dict(known)
    wanted = [name.removesuffix(".md") for name in args.reports]
    unknown = [name for name in wanted if name not in by_name]
    if unknown:
        print(
            f"error: no report in docs/ names its commands: {', '.join(unknown)} "
            f"(`docs/regenerate.py --list` lists those that do)",
            file=sys.stderr,
        )
        return 2
    if args.all == bool(wanted):
        parser.error("name the reports to regenerate, or give --all (not both)")
    chosen = known if args.all else [(name, by_name[name]) for name in wanted]

    subprocess.run(["cargo", "build", "--release"], cwd=ROOT, check=True)
    env = dict(os.environ)
    env["PATH"] = f"{ROOT / 'target' / 'release'}{os.pathsep}{env.get('PATH', '')}"
    failed = []
    for name, commands in chosen:
        print(f"{name}.md: {len(commands)} command(s) …", flush=True)
        for folder in kept_states(commands):
            print(f"{name}.md: resumes from {folder}, which exists (delete it to start afresh)")
        succeeded, seconds = regenerate(name, commands, env)
        outcome = "written" if succeeded else "FAILED"
        print(f"{name}.md: {outcome} in {seconds:.0f} s (log: {LOGS / name}.log)", flush=True)
        if not succeeded:
            failed.append(name)
    if failed:
        print(f"error: not regenerated: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
