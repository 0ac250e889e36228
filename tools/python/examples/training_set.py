#!/usr/bin/env python3
"""A training set for a point-cloud network from a simulated mission.

Every object seen in every scan becomes one sample: the points within RADIUS of its true
centre (so pipe stubs and neighbours stay in, as in a real crop), sampled to a fixed size,
centred, with its class and its pose in the scanner frame. Writes OUT.npz (points N x P x 3,
float32; class_id N; T_scanner_object N x 4 x 4; scan N; instance N) and prints the class
balance (also OUT.json).

    PYTHONPATH=build/release/python /usr/bin/python3 tools/python/examples/training_set.py \\
        --seed 4 --scans 10 --out /tmp/train
"""
import argparse
import collections
import json
import os
import sys
import tempfile

import numpy as np

import pipescan


def quaternion_matrix(position, q):
    x, y, z, w = q
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, position
    return T


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=1, help="random structure and mission seed")
    p.add_argument("--scans", type=int, default=10, help="scans of the orbit")
    p.add_argument("--points", type=int, default=1024, help="points per sample")
    p.add_argument("--radius", type=float, default=0.2, help="crop radius around the object, m")
    p.add_argument("--min-points", type=int, default=100, help="fewer object points: skipped")
    p.add_argument("--out", required=True, help="output path without extension")
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)

    work = tempfile.mkdtemp(prefix="pipescan-train-")
    scene = pipescan.random_scene(a.seed, path=os.path.join(work, "scene.yaml"))
    pipescan.run_mission(scene, pipescan.data_file("scenes/random-orbit.yaml"),
                         os.path.join(work, "mission"), seed=a.seed, scans=a.scans)
    samples, classes, poses, scans, instances = [], [], [], [], []
    for cloud, meta in pipescan.mission_scans(os.path.join(work, "mission")):
        xyz = np.stack([cloud["x"], cloud["y"], cloud["z"]], axis=1)
        for obj in meta["objects_in_view"]:
            if obj["points"] < a.min_points:
                continue
            T = quaternion_matrix(obj["T_scanner_object"]["position_m"],
                                  obj["T_scanner_object"]["quaternion_xyzw"])
            near = np.linalg.norm(xyz - T[:3, 3], axis=1) < a.radius
            idx = np.flatnonzero(near)
            pick = rng.choice(idx, a.points, replace=len(idx) < a.points)
            samples.append((xyz[pick] - T[:3, 3]).astype(np.float32))
            classes.append(obj["class_id"])
            poses.append(T)
            scans.append(meta["index"])
            instances.append(obj["instance"])
    np.savez_compressed(a.out + ".npz", points=np.array(samples), class_id=np.array(classes),
                        T_scanner_object=np.array(poses), scan=np.array(scans),
                        instance=np.array(instances))
    balance = collections.Counter(classes)
    summary = {"samples": len(classes), "points_per_sample": a.points,
               "per_class": {str(c): balance[c] for c in sorted(balance)}}
    with open(a.out + ".json", "w") as f:
        json.dump(summary, f, indent=1)
    print(f"wrote {a.out}.npz: {len(classes)} samples of {a.points} points")
    for c in sorted(balance):
        print(f"  class {c}: {balance[c]:4d} ({100.0 * balance[c] / len(classes):5.1f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
