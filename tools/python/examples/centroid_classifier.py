#!/usr/bin/env python3
"""Your own recogniser in pipescan's closed loop: a nearest-centroid classifier on five shape
statistics, in numpy alone, trained on simulated scans and run beside CVFH and OUR-CVFH.

    E=tools/python/examples/centroid_classifier.py
    export PYTHONPATH=build/release/python
    /usr/bin/python3 $E train --out /tmp/centroid.npz            # random structures 11, 12
    /usr/bin/python3 $E loop --model /tmp/centroid.npz --out /tmp/loop --scans 20
    # the same classifier through the command protocol (docs/your-data.md):
    build/release/tools/pipescan closed-loop --scans 20 --out /tmp/loop-cmd \\
        --classifier-cmd "centroid=/usr/bin/python3 $E serve /tmp/centroid.npz"

The statistics (the crop's three principal extents, the mean and spread of its points'
distance to their centroid) do not change with the crop's position or orientation, so a
classifier trained on objects cut from the ground truth applies to the pipeline's crops.
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

import pipescan


def features(points):
    p = np.asarray(points, dtype=np.float64)[:, :3]
    c = p - p.mean(axis=0)
    extents = np.sqrt(np.maximum(np.linalg.eigvalsh(np.cov(c.T)), 0.0))[::-1]
    r = np.linalg.norm(c, axis=1)
    return np.array([extents[0], extents[1], extents[2], r.mean(), r.std()])


class NearestCentroid:
    """Scores exp(-distance) to each class's centroid in standardised features; 0 for a class
    never seen in training."""

    def __init__(self, mean, scale, centroids):
        self.mean, self.scale, self.centroids = mean, scale, centroids

    @classmethod
    def fit(cls, X, y):
        mean, scale = X.mean(axis=0), X.std(axis=0) + 1e-9
        Z = (X - mean) / scale
        centroids = np.full((6, X.shape[1]), np.nan)
        for c in range(1, 7):
            if np.any(y == c):
                centroids[c - 1] = Z[y == c].mean(axis=0)
        return cls(mean, scale, centroids)

    def __call__(self, points):
        z = (features(points) - self.mean) / self.scale
        d = np.linalg.norm(self.centroids - z, axis=1)
        return np.where(np.isnan(d), 0.0, np.exp(-d)).tolist()


def training_samples(seed, scans, radius=0.2, min_points=100):
    """Each object seen in each scan of an orbit around random structure `seed`: its points
    within `radius` of its true centre (pipe stubs kept, as in a crop) and its class."""
    work = tempfile.mkdtemp(prefix="pipescan-centroid-")
    scene = pipescan.random_scene(seed, path=os.path.join(work, "scene.yaml"))
    pipescan.run_mission(scene, pipescan.data_file("scenes/random-orbit.yaml"),
                         os.path.join(work, "mission"), seed=seed, scans=scans)
    X, y = [], []
    for cloud, meta in pipescan.mission_scans(os.path.join(work, "mission")):
        xyz = np.stack([cloud["x"], cloud["y"], cloud["z"]], axis=1)
        for obj in meta["objects_in_view"]:
            centre = np.array(obj["T_scanner_object"]["position_m"])
            near = np.linalg.norm(xyz - centre, axis=1) < radius
            if obj["points"] >= min_points and near.sum() >= min_points:
                X.append(features(xyz[near]))
                y.append(obj["class_id"])
    return np.array(X), np.array(y)


def load(model_file):
    m = np.load(model_file)
    return NearestCentroid(m["mean"], m["scale"], m["centroids"])


def train(a):
    parts = [training_samples(s, a.scans) for s in a.seeds]
    X, y = np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
    model = NearestCentroid.fit(X, y)
    np.savez(a.out, mean=model.mean, scale=model.scale, centroids=model.centroids)
    print(f"wrote {a.out}: {len(y)} samples from random structures {a.seeds}, classes "
          f"{dict(zip(*np.unique(y, return_counts=True)))}")
    return 0


def serve(a):
    """The command protocol: a PCD path per line in, a JSON list of six scores per line out."""
    model = load(a.model)
    for line in sys.stdin:
        cloud = pipescan.read_pcd(line.strip())
        points = np.stack([cloud["x"], cloud["y"], cloud["z"]], axis=1)
        print(json.dumps(model(points)), flush=True)
    return 0


def loop(a):
    metrics = pipescan.closed_loop(a.out, scans=a.scans, calibration_structures=a.calibration,
                                   calibration_scans=a.calibration_scans,
                                   classifiers={"centroid": load(a.model)})
    m = json.load(open(metrics))
    headline = m["setups"][-1]
    print(f"{metrics}: set-up '{headline['name']}', {m['scans']} scans")
    for name, methods in headline["descriptors"].items():
        s, e2e = methods["semantic"], methods["semantic"]["end_to_end"]
        print(f"  {name:9s} descriptor mean recall {100 * methods['descriptor']['mean_recall']:5.1f} %"
              f", semantic {100 * s['mean_recall']:5.1f} %, end to end "
              f"{100 * e2e['mean_class_recognition']:5.1f} % (mean over classes)")
    return 0


def overhead(a):
    """The closed loop without and with the classifier, alternating, from nothing each time:
    what the classifier adds beyond its own run time (medians)."""
    import shutil
    import time
    model, spent = load(a.model), [0.0]

    def timed(points):
        start = time.perf_counter()
        scores = model(points)
        spent[0] += time.perf_counter() - start
        return scores

    runs = {False: [], True: []}
    for rep in range(a.repeats):
        for with_classifier in (False, True):
            out = os.path.join(a.out, f"run-{rep}-{int(with_classifier)}")
            shutil.rmtree(out, ignore_errors=True)
            spent[0] = 0.0
            start = time.perf_counter()
            pipescan.closed_loop(out, scans=a.scans, calibration_structures=a.calibration,
                                 calibration_scans=a.calibration_scans, threads=2,
                                 classifiers={"centroid": timed} if with_classifier else None)
            runs[with_classifier].append((time.perf_counter() - start, spent[0]))
            print(f"  {'with' if with_classifier else 'without'} the classifier: "
                  f"{runs[with_classifier][-1][0]:.2f} s (in it: {spent[0]:.2f} s)", flush=True)
    without = float(np.median([t for t, _ in runs[False]]))
    within = float(np.median([t for t, _ in runs[True]]))
    own = float(np.median([s for _, s in runs[True]]))
    print(f"medians of {a.repeats}: without {without:.2f} s, with {within:.2f} s, the "
          f"classifier's own time {own:.2f} s; added beyond it: "
          f"{100 * (within - without - own) / without:+.1f} % of the closed loop")
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="step", required=True)
    t = sub.add_parser("train", help="fit the centroids on simulated scans")
    t.add_argument("--seeds", type=int, nargs="+", default=[11, 12],
                   help="random structures to train on (not the scored structure)")
    t.add_argument("--scans", type=int, default=15, help="scans of the orbit around each")
    t.add_argument("--out", required=True, help="the model, .npz")
    s = sub.add_parser("serve", help="answer pipescan's --classifier-cmd protocol")
    s.add_argument("model")
    r = sub.add_parser("loop", help="the default closed loop with the classifier beside CVFH")
    r.add_argument("--model", required=True)
    r.add_argument("--out", required=True)
    r.add_argument("--scans", type=int, default=-1, help="the mission's first N scans")
    r.add_argument("--calibration", type=int, default=5, help="calibration structures")
    r.add_argument("--calibration-scans", type=int, default=30)
    o = sub.add_parser("overhead", help="time the closed loop without and with the classifier")
    o.add_argument("--model", required=True)
    o.add_argument("--out", required=True)
    o.add_argument("--repeats", type=int, default=3)
    o.add_argument("--scans", type=int, default=20)
    o.add_argument("--calibration", type=int, default=2)
    o.add_argument("--calibration-scans", type=int, default=10)
    a = p.parse_args()
    return {"train": train, "serve": serve, "loop": loop, "overhead": overhead}[a.step](a)


if __name__ == "__main__":
    sys.exit(main())
