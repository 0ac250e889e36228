#!/usr/bin/env python3
"""Counts a closed loop's end-to-end recognition again from its observations.csv and the
mission's sidecars, apart from the C++ scoring, and compares the counts with metrics.json.

Every true object in a scan's view with enough points is a sighting; it is right when a
candidate of that scan was matched to it and the method gave that candidate its class.

Usage: check_end_to_end.py CLOSED_LOOP_DIR
"""
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path


def main(folder):
    folder = Path(folder)
    metrics = json.loads((folder / "metrics.json").read_text())
    min_points = metrics["detection"]["min_points_in_view"]
    headline = metrics["setups"][-1]
    rows = list(csv.DictReader((folder / "observations.csv").open()))
    descriptors = sorted({c.split("_")[0] for c in rows[0] if c.endswith("_semantic")}) if rows else []
    manifest = json.loads((folder / "mission" / "manifest.json").read_text())
    sidecars = [f for f in manifest["files"] if f.endswith(".json") and f.startswith("scans/")]
    by_scan = defaultdict(dict)  # scan -> instance -> row (the first candidate matched to it)
    for row in rows:
        if int(row["instance"]) >= 0:
            by_scan[row["scan"]].setdefault(int(row["instance"]), row)
    problems = []
    for d in descriptors:
        for method in ("descriptor", "bayesian", "semantic"):
            in_view, right = defaultdict(int), defaultdict(int)
            detected = 0
            for f in sidecars:
                scan = Path(f).stem
                for o in json.loads((folder / "mission" / f).read_text())["objects_in_view"]:
                    if o["points"] < min_points:
                        continue
                    c = o["class_id"]
                    in_view[c] += 1
                    row = by_scan[scan].get(o["instance"])
                    if row is not None:
                        detected += 1
                        right[c] += int(row[f"{d}_{method}"]) == c
            ours = headline["descriptors"][d][method]["end_to_end"]
            counted = {"sightings": sum(in_view.values()), "detected": detected,
                       "right": sum(right.values())}
            for key, value in counted.items():
                if ours[key] != value:
                    problems.append(f"{d} {method} {key}: metrics.json {ours[key]}, counted {value}")
            for c, n in in_view.items():
                theirs = ours["per_class"][str(c)]
                if (theirs["in_view"], theirs["right"]) != (n, right[c]):
                    problems.append(f"{d} {method} class {c}: metrics.json "
                                    f"{theirs['in_view']}/{theirs['right']}, counted {n}/{right[c]}")
    if not descriptors:
        problems.append("observations.csv has no rows")
    for p in problems:
        print("check_end_to_end:", p, file=sys.stderr)
    if not problems:
        print(f"check_end_to_end: {', '.join(descriptors)}: the counts agree")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
