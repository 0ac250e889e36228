"""The learned classifier's training set and training, end to end on a small dataset:
`pipescan dataset` resumes to the same bytes, a quick training lowers its loss and classifies
held-back structures well above chance, and pipescan refuses weights it cannot run."""

import csv
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import torch

HERE = pathlib.Path(__file__).resolve().parent
TRAIN = HERE.parent / "train_crop_network.py"
PIPESCAN = os.environ.get("PIPESCAN_EXE", "pipescan")


def run(*args, check=True):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, check=check)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("learning") / "dataset"
    run(PIPESCAN, "dataset", "--out", out, "--structures", 12, "--scans", 8, "--keep-scans",
        "--quiet")
    return out


def test_dataset_rows_match_floats_and_a_rerun_keeps_every_byte(dataset):
    card = json.loads((dataset / "card.json").read_text())
    rows = 0
    for s in sorted(dataset.glob("structure-*")):
        if not (s / "crops.csv").exists():
            continue
        n = len((s / "crops.csv").read_text().splitlines()) - 1
        assert (s / "crops.f32").stat().st_size == n * 256 * 3 * 4
        x = np.fromfile(s / "crops.f32", dtype="<f4").reshape(n, 256, 3)
        # Each crop centred on its centroid (the mean of its points, of which these sample).
        assert np.all(np.abs(x.mean(axis=1)) < 0.1)
        rows += n
    assert rows == card["crops"] > 50
    assert sum(card["crops_per_class"].values()) == rows
    before = (dataset / "card.json").read_bytes()
    again = run(PIPESCAN, "dataset", "--out", dataset, "--structures", 12, "--scans", 8,
                "--keep-scans")
    assert "12 reused" in again.stdout
    assert (dataset / "card.json").read_bytes() == before


@pytest.fixture(scope="module")
def weights(dataset, tmp_path_factory):
    out = tmp_path_factory.mktemp("weights") / "net.pt"
    run(sys.executable, TRAIN, "--data", dataset, "--out", out, "--quick", "--held-back", 3)
    return out


def test_quick_training_learns_and_generalises_to_held_back_structures(weights):
    report = json.loads(weights.with_suffix(".json").read_text())
    epochs = report["epochs"]
    assert epochs[-1]["loss"] < 0.8 * epochs[0]["loss"]
    held = report["held_back_crops_per_class"]
    # Chance is 1/6 for a balanced guess, the largest class's share for a constant one.
    chance = max(1 / 6, max(held) / sum(held))
    best = max(e["held_back_accuracy"] for e in epochs)
    assert best > chance + 0.1, (best, chance)
    # The file pipescan runs: TorchScript with its description inside.
    files = {"pipescan.json": ""}
    torch.jit.load(str(weights), _extra_files=files)
    info = json.loads(files["pipescan.json"])
    assert info["architecture"] == "pointnet" and info["points"] == 256


def test_pipescan_runs_the_network_as_python_does(dataset, weights, tmp_path):
    """A mission's scans through `pipescan recognize --descriptor pointnet` (the crop cut, put in
    its frame and sampled in C++, the network run by libtorch) answer what the trained module
    answers in Python on the dataset's copy of the same crops."""
    structure = sorted(s for s in dataset.glob("structure-*") if (s / "mission").is_dir())[0]
    db = tmp_path / "db"
    run(PIPESCAN, "views", "--out", db, "--level", 0, "--quiet")
    out = tmp_path / "recognized"
    run(PIPESCAN, "recognize", structure / "mission", "--db", db, "--out", out,
        "--descriptor", "pointnet", "--network", weights, "--quiet")
    module = torch.jit.load(str(weights))
    module.eval()
    x = np.fromfile(structure / "crops.f32", dtype="<f4").reshape(-1, 256, 3)
    with open(structure / "crops.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with torch.no_grad():
        p = torch.softmax(module(torch.from_numpy(x)).double(), 1).numpy()
    compared = 0
    for i, row in enumerate(rows):
        scan = json.loads((out / f"scan-{int(row['scan']):04d}.json").read_text())
        crop = scan["objects"][int(row["crop"])]
        answer = crop["recognition"]["pointnet"]
        assert answer["class_id"] == int(np.argmax(p[i])) + 1, (row, answer, p[i])
        # The share of the best class is 1 / its distance; rounded to 1e-4 in pipescan.
        assert abs(1 / answer["distance"] - p[i].max()) < 3e-4
        compared += 1
    assert compared == len(rows) > 10


def test_weights_of_another_architecture_are_refused_naming_the_file(tmp_path):
    class Other(torch.nn.Module):
        def forward(self, x: torch.Tensor) -> torch.Tensor:
            return x.sum(1)

    bad = tmp_path / "other.pt"
    info = {"architecture": "dgcnn", "version": 1, "points": 256, "min_points": 16}
    torch.jit.save(torch.jit.script(Other()), str(bad), _extra_files={"pipescan.json": json.dumps(info)})
    scan = tmp_path / "scan.pcd"
    scan.write_text("not read: the weights are refused first\n")
    r = run(PIPESCAN, "recognize", scan, "--db", tmp_path, "--out", tmp_path / "out",
            "--descriptor", "pointnet", "--network", bad, check=False)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1
    assert str(bad) in r.stderr and "architecture 'dgcnn'" in r.stderr
    assert not (tmp_path / "out").exists()
