#!/usr/bin/env python3
"""Trains pipescan's learned crop classifier on a `pipescan dataset` folder.

The network is a PointNet (Qi et al., CVPR 2017): a shared per-point MLP, a max over the
points, a classifier on the pooled feature. It reads the crop in its crop frame (centroid at
the origin, z along the line of sight, x along the crop's longest extent across it; see
docs/learned.md), so the transform networks of the original are left out. The output is a
TorchScript file with pipescan.json inside, which `pipescan recognize --descriptor pointnet`
and the closed loop run through libtorch.

Deterministic on the CPU: every draw comes from --seed, PyTorch runs its deterministic
algorithms on a fixed number of threads (--threads), so the same dataset and arguments give
the same weights on the same machine.
"""

import argparse
import csv
import json
import math
import pathlib
import sys
import time

import numpy as np
import torch

ARCHITECTURE = "pointnet"
VERSION = 1
CLASS_NAMES = ["Ball-Valve", "Elbow", "R-Tee", "R-Socket", "Butterfly-Valve", "3-Way-Ball-Valve"]


class PointNet(torch.nn.Module):
    """Per-point MLP 3-64-128-width, max pooling over the points, MLP width-width/2-6."""

    def __init__(self, classes: int = 6, width: int = 256, dropout: float = 0.3):
        super().__init__()
        layers = []
        widths = [3, 64, 128, width]
        for a, b in zip(widths[:-1], widths[1:]):
            layers += [torch.nn.Conv1d(a, b, 1), torch.nn.BatchNorm1d(b), torch.nn.ReLU()]
        self.features = torch.nn.Sequential(*layers)
        self.head = torch.nn.Sequential(
            torch.nn.Linear(width, width // 2), torch.nn.BatchNorm1d(width // 2), torch.nn.ReLU(),
            torch.nn.Dropout(dropout), torch.nn.Linear(width // 2, classes))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        # x: batch x points x 3 (metres, crop frame) -> batch x classes (logits)
        f = self.features(x.transpose(1, 2))
        return self.head(torch.max(f, dim=2)[0])


def fail(message: str, code: int = 2):
    print(f"train_crop_network: {message}", file=sys.stderr)
    sys.exit(code)


def load_dataset(folder: pathlib.Path, points: int):
    """Every labelled crop (class 1..6) of the dataset: inputs, labels (0..5), structure seeds."""
    card = folder / "card.json"
    if not card.is_file():
        fail(f"{card}: no data card (is {folder} a finished `pipescan dataset` folder?)")
    meta = json.loads(card.read_text())
    if meta["settings"]["points"] != points:
        fail(f"{card}: crops of {meta['settings']['points']} points, not --points {points}")
    xs, ys, seeds = [], [], []
    for s in sorted(folder.glob("structure-*")):
        rows_file, floats_file = s / "crops.csv", s / "crops.f32"
        if not rows_file.is_file():
            continue  # a skipped draw
        with open(rows_file, newline="") as f:
            rows = list(csv.DictReader(f))
        x = np.fromfile(floats_file, dtype="<f4")
        if x.size != len(rows) * points * 3:
            fail(f"{floats_file}: {x.size} floats for {len(rows)} crops of {points} points")
        x = x.reshape(len(rows), points, 3)
        labels = np.array([int(r["class_id"]) for r in rows], dtype=np.int64)
        keep = labels > 0
        xs.append(x[keep])
        ys.append(labels[keep] - 1)
        seeds.append(np.array([int(r["structure_seed"]) for r in rows], dtype=np.int64)[keep])
    if not xs:
        fail(f"{folder}: no crops")
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(seeds), meta


def augment(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """What the crop frame leaves free: a small turn about the line of sight (z), the x axis's
    sign on near-symmetric crops, a few millimetres of noise and of size, fewer points."""
    n, p, _ = x.shape
    angle = rng.normal(0.0, math.radians(10.0), n) + np.where(rng.random(n) < 0.2, math.pi, 0.0)
    c, s = np.cos(angle), np.sin(angle)
    out = np.empty_like(x)
    out[:, :, 0] = c[:, None] * x[:, :, 0] - s[:, None] * x[:, :, 1]
    out[:, :, 1] = s[:, None] * x[:, :, 0] + c[:, None] * x[:, :, 1]
    out[:, :, 2] = x[:, :, 2]
    out *= rng.uniform(0.97, 1.03, (n, 1, 1))
    out += np.clip(rng.normal(0.0, 0.002, out.shape), -0.006, 0.006)
    thin = rng.random(n) < 0.3  # a crop seen with a quarter to all of its points
    for i in np.nonzero(thin)[0]:
        k = int(rng.integers(p // 4, p + 1))
        out[i] = out[i][rng.integers(0, k, p)]
    return out.astype(np.float32)


def recall_per_class(model, x, y, batch=256):
    model.eval()
    predicted = []
    with torch.no_grad():
        for i in range(0, len(x), batch):
            predicted.append(model(torch.from_numpy(x[i:i + batch])).argmax(1).numpy())
    predicted = np.concatenate(predicted) if predicted else np.zeros(0, dtype=np.int64)
    recalls = [float((predicted[y == c] == c).mean()) if (y == c).any() else float("nan")
               for c in range(6)]
    return recalls, float((predicted == y).mean()) if len(y) else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, type=pathlib.Path, help="a `pipescan dataset` folder")
    ap.add_argument("--out", required=True, type=pathlib.Path, help="weights file to write (.pt)")
    ap.add_argument("--width", type=int, default=256,
                    help="the per-point MLP's last width (the pooled feature); the head is half")
    ap.add_argument("--epochs", type=int, default=60)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--lr", type=float, default=1e-3, help="AdamW's learning rate (cosine decay)")
    ap.add_argument("--points", type=int, default=256)
    ap.add_argument("--min-points", type=int, default=16)
    ap.add_argument("--held-back", type=int, default=10,
                    help="structures whose seed is 0 modulo this are held back for validation")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="a few epochs, for the tests")
    ap.add_argument("--report", type=pathlib.Path, help="JSON of the training (default: OUT.json)")
    a = ap.parse_args()
    if a.quick:
        a.epochs = min(a.epochs, 25)
    if a.epochs < 1 or a.batch < 2 or a.held_back < 2:
        fail("--epochs >= 1, --batch >= 2 and --held-back >= 2")

    torch.manual_seed(a.seed)
    torch.use_deterministic_algorithms(True)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(a.seed)

    x, y, seeds, meta = load_dataset(a.data, a.points)
    held = seeds % a.held_back == 0
    if not held.any() or held.all():
        fail(f"{a.data}: --held-back {a.held_back} leaves no training or no validation structure")
    xt, yt, xv, yv = x[~held], y[~held], x[held], y[held]
    counts = np.bincount(yt, minlength=6)
    # Mean recall is the target, so each class weighs as much as any other.
    weights = torch.tensor(np.where(counts > 0, counts.sum() / np.maximum(counts, 1) / 6, 0.0),
                           dtype=torch.float32)
    print(f"train: {len(yt)} crops {counts.tolist()}, held back: {len(yv)} crops "
          f"({int(np.unique(seeds[held]).size)} structures)", file=sys.stderr)

    model = PointNet(width=a.width)
    optimiser = torch.optim.AdamW(model.parameters(), lr=a.lr, weight_decay=1e-4)
    steps = a.epochs * math.ceil(len(yt) / a.batch)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, a.lr, total_steps=steps)
    loss_fn = torch.nn.CrossEntropyLoss(weight=weights, label_smoothing=0.05)
    history, best, best_state = [], -1.0, None
    start = time.monotonic()
    for epoch in range(a.epochs):
        model.train()
        order = rng.permutation(len(yt))
        total, batches = 0.0, 0
        for i in range(0, len(order) - 1, a.batch):
            idx = order[i:i + a.batch]
            if len(idx) < 2:
                break  # batch norm needs two
            xb = torch.from_numpy(augment(xt[idx], rng))
            loss = loss_fn(model(xb), torch.from_numpy(yt[idx]))
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            total += float(loss)
            batches += 1
        recalls, accuracy = recall_per_class(model, xv, yv)
        mean_recall = float(np.nanmean(recalls))
        history.append({"epoch": epoch + 1, "loss": total / max(batches, 1),
                        "held_back_accuracy": accuracy, "held_back_mean_recall": mean_recall,
                        "held_back_recall": recalls})
        print(f"epoch {epoch + 1}/{a.epochs}: loss {total / max(batches, 1):.4f}, held back "
              f"accuracy {accuracy:.3f}, mean recall {mean_recall:.3f} "
              f"({time.monotonic() - start:.0f} s)", file=sys.stderr)
        if mean_recall > best:
            best = mean_recall
            best_state = {k: v.clone() for k, v in model.state_dict().items()}

    model.load_state_dict(best_state)
    model.eval()
    info = {"architecture": ARCHITECTURE, "version": VERSION, "points": a.points,
            "min_points": a.min_points, "dataset": meta["key"],
            "description": f"PointNet ({a.width}) on {len(yt)} crops of {meta['structures_with_crops']} "
                           f"random structures, {a.epochs} epochs, held-back mean recall "
                           f"{best:.3f}"}
    a.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = a.out.with_name(a.out.name + ".tmp")
    torch.jit.save(torch.jit.script(model), str(tmp), _extra_files={"pipescan.json": json.dumps(info)})
    tmp.replace(a.out)
    # No paths of this machine and no clock in the report: what it was trained on is the data
    # card's key and command.
    report = {"info": info,
              "settings": {k: v for k, v in vars(a).items() if k not in ("data", "out", "report")},
              "dataset_command": meta["command"],
              "train_crops_per_class": counts.tolist(),
              "held_back_crops_per_class": np.bincount(yv, minlength=6).tolist(),
              "classes": CLASS_NAMES, "best_held_back_mean_recall": best, "epochs": history}
    report_file = a.report or a.out.with_suffix(".json")
    report_file.write_text(json.dumps(report, indent=1) + "\n")
    print(f"wrote {a.out}: held-back mean recall {best:.3f}", file=sys.stderr)


if __name__ == "__main__":
    main()
