"""A classifier written in Python inside the closed loop: called on every described crop,
calibrated on the calibration crops, scored in its own rows; its failures named by crop."""
import json
import math
import os
import subprocess

import numpy as np
import pytest

import pipescan

EXE = os.environ.get("PIPESCAN_EXE", "pipescan")


@pytest.fixture(scope="module")
def mission(tmp_path_factory):
    d = tmp_path_factory.mktemp("classifiers")
    subprocess.run([EXE, "views", "--level", "0", "--quiet", "--out", str(d / "db")], check=True)
    scene = pipescan.load_scene(pipescan.data_file("scenes/test-structure.yaml"))
    pipescan.run_mission(scene, pipescan.data_file("scenes/test-mission.yaml"), str(d / "m"),
                         seed=1, scans=3)
    return d


def loop(d, out, classifiers, **kw):
    return pipescan.closed_loop(str(d / out), mission=str(d / "m"), db=str(d / "db"),
                                calibration_structures=1, calibration_scans=3,
                                classifiers=classifiers, **kw)


def test_a_python_classifier_is_a_descriptor_of_its_own(mission):
    crops = []

    def extent_rule(points):  # the longest extent's decimetre picks the class
        assert points.dtype == np.float32 and points.shape[1] == 3
        crops.append(len(points))
        scores = [0.1] * 6
        scores[min(5, int(10 * float(np.ptp(points, axis=0).max())))] = 1.0
        return scores

    metrics = json.load(open(loop(mission, "out", {"extent": extent_rule})))
    headline = metrics["setups"][-1]["descriptors"]
    assert sorted(headline) == ["cvfh", "extent", "ourcvfh"]  # JSON objects keep no order
    model = headline["extent"]["observation_model"]
    assert "crops of 3-scan orbits" in model["source"]  # calibrated on the calibration crops
    assert headline["extent"]["semantic"]["observations"] == headline["cvfh"]["semantic"][
        "observations"]
    # Called on every described crop of the mission and of the calibration structure.
    described = 0
    for name in sorted(os.listdir(mission / "out" / "recognize")):
        if name.startswith("scan-"):
            scan = json.load(open(mission / "out" / "recognize" / name))
            for o in scan["objects"]:
                if "not_described" not in o:
                    described += 1
                    r = o["recognition"]["extent"]
                    shares = [1 / s["distance"] for s in r["ranking"]]
                    assert r["ranking"][0]["class_id"] == r["class_id"]
                    assert math.isclose(sum(shares), 1.0, rel_tol=1e-9)
    assert described > 20 and len(crops) > described
    report = open(mission / "out" / "report.md").read()
    assert "| extent |" in report
    assert (mission / "out" / "twin-extent.yaml").exists()


@pytest.mark.parametrize("fn, says", [
    (lambda p: 1 / 0, "ZeroDivisionError"),
    (lambda p: [float("nan")] * 6, "score of class 1 is nan"),
    (lambda p: [1, 0, 0, 0, 0], "returned 5 scores, not 6"),
    (lambda p: [-1, 0, 0, 0, 0, 2], "score of class 1 is -1"),
    (lambda p: [0] * 6, "every score is 0"),
    (lambda p: "valve", "not a sequence of numbers"),
])
def test_a_failing_classifier_is_named_with_the_crop(mission, fn, says):
    with pytest.raises(RuntimeError) as e:
        loop(mission, "bad", {"bad": fn})
    assert "classifier 'bad'" in str(e.value) and " crop " in str(e.value), str(e.value)
    assert says in str(e.value), str(e.value)


def test_a_classifier_that_is_no_function_or_has_a_bad_name_is_refused(mission):
    with pytest.raises(TypeError):
        loop(mission, "x", {"x": 3})
    with pytest.raises(ValueError):
        loop(mission, "x", {"Bad Name": lambda p: [1] * 6})
    with pytest.raises(ValueError):
        loop(mission, "x", {"cvfh": lambda p: [1] * 6})
    with pytest.raises(ValueError):
        loop(mission, "x", {"a": lambda p: [1] * 6}, setup="paper")
