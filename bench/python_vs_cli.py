#!/usr/bin/python3
"""The Python module's speed target: a scan from Python within 10 % of the command's time.

    PYTHONPATH=build/release/python bench/python_vs_cli.py [--exe build/release/tools/pipescan]
                                                           [--repeats 5] [--scene FILE]

Both sides do the same work: load the scene, scan it from the same pose (same seed, same
motion) and write the labelled PCD. The command is timed as a user runs it (a process each
time, which includes loading its libraries); Python is timed in one interpreter with the module
imported once (as a script that makes many scans would), and in a new interpreter each time
(which adds Python's and numpy's start-up). Medians of --repeats runs; the scan
alone (no file) is printed too, and the two PCDs are checked to be the same bytes.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import pipescan


def median_seconds(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", default=os.path.join(here, "..", "build", "release", "tools",
                                                      "pipescan"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scene", default=pipescan.data_file("scenes/test-structure.yaml"))
    args = parser.parse_args()
    if args.repeats < 1:
        sys.exit("python_vs_cli.py: --repeats must be 1 or more")
    pose = dict(from_=(0.9, -2.4, 1.7), look_at=(0.05, 0, 0.5), velocity=(0.1, 0, 0), seed=7)
    with tempfile.TemporaryDirectory() as tmp:
        cli_pcd, py_pcd = os.path.join(tmp, "cli.pcd"), os.path.join(tmp, "py.pcd")
        command = [args.exe, "scan", args.scene, "--out", cli_pcd, "--seed", "7", "--velocity",
                   "0.1,0,0", "--from", "0.9,-2.4,1.7", "--look-at", "0.05,0,0.5", "--quiet",
                   "--threads", "0"]

        def cli():
            subprocess.run(command, check=True)

        def python():
            scene = pipescan.load_scene(args.scene)
            cloud, _ = pipescan.scan(scene, **pose)
            pipescan.write_pcd(py_pcd, cloud)

        script = ("import pipescan\n"
                  f"s = pipescan.load_scene({args.scene!r})\n"
                  "c, _ = pipescan.scan(s, from_=(0.9, -2.4, 1.7), look_at=(0.05, 0, 0.5), "
                  "velocity=(0.1, 0, 0), seed=7)\n"
                  f"pipescan.write_pcd({py_pcd!r}, c)\n")

        def fresh_python():
            subprocess.run([sys.executable, "-c", script], check=True)

        scene = pipescan.load_scene(args.scene)
        cli()
        python()  # warm both (page cache, the command's module)
        cli_s = median_seconds(cli, args.repeats)
        py_s = median_seconds(python, args.repeats)
        fresh_s = median_seconds(fresh_python, args.repeats)
        import_s = median_seconds(
            lambda: subprocess.run([sys.executable, "-c", "import pipescan"], check=True),
            args.repeats)
        scan_s = median_seconds(lambda: pipescan.scan(scene, **pose), args.repeats)
        points = len(pipescan.read_pcd(py_pcd))
        with open(cli_pcd, "rb") as a, open(py_pcd, "rb") as b:
            same = a.read() == b.read()
    print(f"scan of {os.path.basename(args.scene)} ({points} points), medians of {args.repeats}")
    print(f"  {'pipescan scan (a process: load, scan, write)':48s} {cli_s:8.3f} s")
    print(f"  {'Python load_scene + scan + write_pcd':48s} {py_s:8.3f} s   "
          f"({100 * (py_s / cli_s - 1):+.1f} %, target within 10 %)")
    print(f"  {'Python scan alone (scene loaded)':48s} {scan_s:8.3f} s")
    print(f"  {'the same in a new interpreter (a process)':48s} {fresh_s:8.3f} s   "
          f"({100 * (fresh_s / cli_s - 1):+.1f} %)")
    label = '  of which python3 -c "import pipescan"'
    print(f"  {label:48s} {import_s:8.3f} s")
    print(f"  {'PCDs the same bytes':48s} {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
