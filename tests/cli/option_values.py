#!/usr/bin/env python3
"""Every option of every subcommand, given each hostile value, ends in one of two ways.

Read from `pipescan ... --help` (so a new option is covered the day it is added), each option
that takes a value is given, on top of a command line that is otherwise valid: an empty string,
nan, inf, -1, 1e300, a path with a 300-character name, a folder and /dev/null. The outcome must
be either

- refused: exit 2 and exactly one line on stderr that names the option (or, for a path the
  command accepted as a path, the file it found wrong), or
- accepted: the command goes on as it does without the option: exit 0, or the same exit and
  line as the base command line, or still working when the time is up (a long job started).
  An empty string, the 300-character name and /dev/null are never valid: they must be refused.

Anything else fails: a crash or signal, exit 1 (an environment failure for an input mistake), a
message over several lines, or exit 2 with a line that does not say which input is wrong.

Usage: option_values.py PIPESCAN_EXE SOURCE_DIR
"""

import concurrent.futures
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile

SECONDS = 4  # a run still going after this is a job that started: the value was accepted
LONG = "{T}/" + "p" * 300
VALUES = ["", "nan", "inf", "-1", "1e300", LONG, "{T}/folder", "/dev/null"]
# Never a valid value of any option: no file can have the name, and no input or output of
# pipescan is a device. These must be refused, never taken as absent or passed on.
NEVER_VALID = ("", LONG, "/dev/null")


def base_lines(src, fx):
    """A valid command line per leaf subcommand; positionals by name, options by flag."""
    scene = f"{src}/scenes/test-structure.yaml"
    mission = f"{src}/scenes/test-mission.yaml"
    return {
        ("models", "generate"): {"--out": "{T}/models"},
        ("models", "check"): {"FILE": f"{src}/models/elbow.glb"},
        ("scene", "check"): {"SCENE": scene},
        ("scene", "random"): {"--out": "{T}/r.yaml"},
        ("scene", "export"): {"SCENE": scene, "--out": "{T}/s.glb"},
        ("scene", "render"): {"SCENE": scene, "--out": "{T}/r.png", "--width": "64",
                              "--height": "64"},
        ("scan",): {"SCENE": scene, "--out": "{T}/s.pcd"},
        ("mission",): {"SCENE": scene, "--trajectory": mission, "--scans": "1",
                       "--out": "{T}/m"},
        ("views",): {"--level": "0", "--out": "{T}/db"},
        ("dataset",): {"--structures": "1", "--scans": "1", "--out": "{T}/ds"},
        ("confusion",): {"--db": f"{fx}/db", "--views": "2", "--out": "{T}/c"},
        ("recognize",): {"input": f"{fx}/m/scans/scan-0000.pcd", "--db": f"{fx}/db",
                         "--out": "{T}/r"},
        ("closed-loop",): {"--scans": "1", "--out": "{T}/cl"},
        ("calibrate",): {"--calibration-structures": "1", "--calibration-scans": "1",
                         "--out": "{T}/cal"},
        ("benchmark",): {"--structures": "1", "--scans": "1", "--track": "clear",
                         "--out": "{T}/bench"},
        ("merge",): {"CELL": f"{fx}/cell", "--out": "{T}/merged"},
        ("export", "rosbag"): {"MISSION_DIR": f"{fx}/m", "--out": "{T}/m.bag"},
        ("import", "rosbag"): {"BAG": f"{fx}/m.bag", "--out": "{T}/imp",
                               "--odometry-topic": "/pipescan/odometry/navigation"},
        ("bench", "scan"): {"--repeats": "1"},
        ("bench", "mission"): {"--repeats": "1"},
        ("bench", "pipeline"): {"--scans": "1"},
        ("bench", "recognition"): {},
        ("bench", "closed-loop"): {},
    }


def run(exe, words, tmp):
    os.makedirs(f"{tmp}/folder")
    args = [w.replace("{T}", tmp) for w in words]
    # In the run's own folder: a relative value ("nan", "-1") an output option accepts is
    # written there, and an input option finds nothing there. In a session of its own, so that
    # a job it started (the benchmark's Snakemake and cells) is stopped with it.
    p = subprocess.Popen([exe] + args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, errors="replace", cwd=tmp,
                         start_new_session=True)
    try:
        _, err = p.communicate(timeout=SECONDS)
        return p.returncode, err
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return "running", ""


def help_of(exe, words):
    return subprocess.run([exe] + list(words) + ["--help"], capture_output=True, text=True,
                          check=True).stdout


def subcommands(text):
    section = text.split("Subcommands:\n", 1)
    if len(section) < 2:
        return []
    return [m.group(1) for m in re.finditer(r"^  (\S+)", section[1], re.M)]


def options(text):
    """(name, takes_value, positional) of each entry under Positionals: and Options:."""
    found = []
    for title, positional in (("Positionals:", True), ("Options:", False)):
        if title not in text:
            continue
        body = text.split(title + "\n", 1)[1].split("\n\n", 1)[0]
        for line in body.splitlines():
            m = re.match(r"^  (\S.*?)(?:  |$)", line)
            if not m:
                continue
            words = m.group(1).split()
            name = words[0].split(",")[-1]
            if name in ("--help", "--version"):
                continue
            found.append((name, len(words) > 1, positional))
    return found


def command_line(leaf, positionals, base, name=None, value=None):
    given = dict(base)
    if name is not None:
        given[name] = value
    words = list(leaf) + [given[p] for p in positionals if p in given]
    for key, v in given.items():
        if key not in positionals:
            words += [key, v]
    return words


def outcome_of(exe, words):
    """(exit or "running", stderr with the run's own folder written {T}) in a fresh folder."""
    with tempfile.TemporaryDirectory(prefix="pipescan-option-") as tmp:
        code, err = run(exe, words, tmp)
        return code, err.replace(tmp, "{T}")


def judge(leaf, name, value, outcome, baseline):
    code, err = outcome
    label = f"pipescan {' '.join(leaf)} {name} {value!r}"
    if value in NEVER_VALID and code != 2:
        return f"{label}: accepted (exit {code}), but it is never a valid value"
    if code == 0 or code == "running" or outcome == baseline:
        return None
    lines = err.splitlines()
    if code != 2:
        return f"{label}: exit {code} (want 0 or 2): {err.strip()[:300]}"
    if len(lines) != 1:
        return f"{label}: {len(lines)} lines on stderr (want 1): {err.strip()[:300]}"
    if name not in lines[0] and not (value.startswith(("/", "{T}")) and value in lines[0]):
        return f"{label}: the line names neither the option nor the file: {lines[0][:300]}"
    return None


def main():
    exe, src = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    fx = tempfile.mkdtemp(prefix="pipescan-options-")
    try:
        for words in (["views", "--level", "0", "--quiet", "--out", f"{fx}/db"],
                      ["mission", f"{src}/scenes/test-structure.yaml", "--trajectory",
                       f"{src}/scenes/test-mission.yaml", "--scans", "1", "--quiet", "--out",
                       f"{fx}/m"],
                      ["export", "rosbag", f"{fx}/m", "--quiet", "--out", f"{fx}/m.bag"]):
            subprocess.run([exe] + words, check=True)
        os.makedirs(f"{fx}/cell")
        bases = base_lines(src, fx)

        leaves = []
        for sub in subcommands(help_of(exe, [])):
            inner = subcommands(help_of(exe, [sub]))
            leaves += [(sub, i) for i in inner] if inner else [(sub,)]
        missing = [leaf for leaf in leaves if leaf not in bases]
        if missing:
            print(f"no base command line for {missing}: add one to base_lines()")
            return 1

        cases, layouts = [], {}
        for leaf in leaves:
            text = help_of(exe, leaf)
            usage = text.split("Usage: ", 1)[1].splitlines()[0]
            entries = options(text)
            positionals = sorted((n for n, _, p in entries if p), key=usage.find)
            layouts[leaf] = positionals
            cases += [(leaf, name, v) for name, takes, _ in entries if takes for v in VALUES]

        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            baselines = dict(zip(leaves, pool.map(
                lambda leaf: outcome_of(exe, command_line(leaf, layouts[leaf], bases[leaf])),
                leaves)))

        def one(case):
            leaf, name, value = case
            words = command_line(leaf, layouts[leaf], bases[leaf], name, value)
            return judge(leaf, name, value, outcome_of(exe, words), baselines[leaf])

        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            failures = [f for f in pool.map(one, cases) if f]
        for f in failures:
            print(f)
        print(f"{len(cases) - len(failures)} passed, {len(failures)} failed")
        return 1 if failures else 0
    finally:
        shutil.rmtree(fx, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
