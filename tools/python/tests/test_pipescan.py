"""The Python module against the command: run by ctest (Python.Pytest) with
PYTHONPATH at the build's python/ folder and PIPESCAN_EXE naming the command."""
import collections
import os
import subprocess

import numpy as np
import pytest

import pipescan

EXE = os.environ.get("PIPESCAN_EXE", "pipescan")
SCENE = pipescan.data_file("scenes/test-structure.yaml")
MISSION = pipescan.data_file("scenes/test-mission.yaml")
CLOUD_FIELDS = ["x", "y", "z", "intensity", "label", "instance", "line", "t"]


def run(*args):
    return subprocess.run([EXE, *args], check=True, capture_output=True, text=True)


def test_a_scan_from_python_is_the_commands_scan_point_for_point(tmp_path):
    pose = ["--from", "0.9,-2.4,1.7", "--look-at", "0.05,0,0.5"]
    run("scan", SCENE, "--out", str(tmp_path / "cli.pcd"), "--seed", "7", "--velocity",
        "0.1,0,0", "--quiet", *pose)
    scene = pipescan.load_scene(SCENE)
    cloud, info = pipescan.scan(scene, from_=(0.9, -2.4, 1.7), look_at=(0.05, 0, 0.5),
                                velocity=(0.1, 0, 0), seed=7)
    cli = pipescan.read_pcd(str(tmp_path / "cli.pcd"))
    assert len(cloud) > 10000
    assert cloud.dtype == pipescan.point_dtype
    assert np.array_equal(cloud, cli)  # every field of every point, bit for bit
    assert info["T_world_scanner_true"].shape == (4, 4)


def test_numpy_round_trips_through_a_pcd(tmp_path):
    rng = np.random.default_rng(3)
    cloud = np.zeros(1000, dtype=pipescan.point_dtype)
    for f in ("x", "y", "z", "intensity", "t", "gx", "gy", "gz"):
        cloud[f] = rng.normal(size=1000).astype(np.float32)
    for f in ("label", "instance", "line"):
        cloud[f] = rng.integers(0, 2**31, size=1000)
    pipescan.write_pcd(str(tmp_path / "a.pcd"), cloud)
    assert np.array_equal(pipescan.read_pcd(str(tmp_path / "a.pcd")), cloud)
    # A plain x y z array is taken too, the other fields 0.
    xyz = np.zeros(5, dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    xyz["z"] = 2.0
    pipescan.write_pcd(str(tmp_path / "b.pcd"), xyz)
    back = pipescan.read_pcd(str(tmp_path / "b.pcd"))
    assert np.all(back["z"] == 2.0) and np.all(back["label"] == 0)


def test_bad_input_raises_the_commands_one_line_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("objects:\n  - {id: a, model: gate-valve, position: [0, 0, 1]}\n")
    with pytest.raises(pipescan.InputError) as e:
        pipescan.load_scene(str(bad))
    assert "bad.yaml:2: unknown model 'gate-valve'" in str(e.value)
    assert isinstance(e.value, ValueError)
    scene = pipescan.load_scene(SCENE)
    with pytest.raises(pipescan.InputError, match="same point"):
        pipescan.scan(scene, from_=(1, 1, 1), look_at=(1, 1, 1))
    with pytest.raises(pipescan.InputError, match="deskew"):
        pipescan.scan(scene, deskew="sideways")
    with pytest.raises(pipescan.InputError, match="x, y and z"):
        pipescan.write_pcd(str(tmp_path / "c.pcd"), np.zeros(3))
    # Ranges are the libraries' own: the same refusal whoever calls, and nothing written.
    with pytest.raises(pipescan.InputError, match=r"noise_scale must be 0 to 1e6 \(got -1\)"):
        pipescan.scan(scene, noise_scale=-1.0)
    with pytest.raises(pipescan.InputError, match=r"level must be 0 to 3 \(got 7\)"):
        pipescan.build_database(str(tmp_path / "db"), level=7)
    with pytest.raises(pipescan.InputError, match=r"distances must be 0.5 to 10 m"):
        pipescan.build_database(str(tmp_path / "db"), distances=[20.0])
    assert not (tmp_path / "db").exists()


def test_ijcbb_pairs_objects_seen_after_a_known_motion():
    world = np.array([[0, 0, 0], [1.0, 0, 0], [0, 0.7, 0], [0.4, 1.3, 0.5]])
    c, s = np.cos(0.1), np.sin(0.1)
    T = np.array([[c, -s, 0, 0.3], [s, c, 0, -0.2], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    measured = (np.linalg.inv(T) @ np.c_[world, np.ones(4)].T).T[:, :3]
    r = pipescan.ijcbb(measured[::-1], world)
    assert r["pairing"] == [3, 2, 1, 0]
    assert np.allclose(r["T_features_measurements"], T, atol=1e-9)


def test_a_mission_bag_holds_every_scan_pose_and_frame(tmp_path):
    rosbag = pytest.importorskip("rosbag")
    scene = pipescan.load_scene(SCENE)
    summary = pipescan.run_mission(scene, MISSION, str(tmp_path / "m"), seed=2, scans=3)
    assert summary["scans"] == 3
    run("export", "rosbag", str(tmp_path / "m"), "--out", str(tmp_path / "m.bag"), "--quiet")
    scans = list(pipescan.mission_scans(str(tmp_path / "m")))
    nav_rows = sum(1 for _ in open(tmp_path / "m" / "navigation.csv")) - 1
    counts = collections.Counter()
    clouds = []
    with rosbag.Bag(str(tmp_path / "m.bag")) as bag:
        for topic, msg, t in bag.read_messages():
            counts[topic] += 1
            if topic == "/pipescan/scan":
                clouds.append(msg)
                assert msg.header.frame_id == "scanner"
                assert [f.name for f in msg.fields] == CLOUD_FIELDS
            elif topic == "/tf_static":
                tf = msg.transforms[0]
                assert (tf.header.frame_id, tf.child_frame_id) == ("body", "scanner")
            elif topic == "/tf":
                tf = msg.transforms[0]
                assert (tf.header.frame_id, tf.child_frame_id) == ("world", "body")
            elif topic.startswith("/pipescan/odometry/"):
                assert (msg.header.frame_id, msg.child_frame_id) == ("world", "body")
            if topic == "/tf":  # a TFMessage has no header: its transform's stamp is the time
                assert t == msg.transforms[0].header.stamp
            elif topic != "/tf_static":
                assert t == msg.header.stamp, topic
    assert counts["/pipescan/scan"] == 3
    # Every navigation sample and every scan's start (a start on a sample's time counts once).
    nav_times = [float(line.split(",")[0]) for line in open(tmp_path / "m" / "navigation.csv")
                 if line[0].isdigit()]
    starts = [meta["t_start_s"] for _, meta in scans]
    samples = nav_rows + sum(all(abs(s - t) >= 1e-9 for t in nav_times) for s in starts)
    assert counts["/pipescan/odometry/true"] == samples
    assert counts["/pipescan/odometry/navigation"] == samples
    assert counts["/tf"] == samples
    assert counts["/tf_static"] == 1
    # One cloud equal to its PCD, field by field; stamped with its scan's start (+1 s offset).
    cloud, meta = scans[1]
    msg = clouds[1]
    assert abs(msg.header.stamp.to_sec() - (meta["t_start_s"] + 1.0)) < 1e-6
    dtype = np.dtype({"names": CLOUD_FIELDS,
                      "formats": ["<f4"] * 4 + ["<u4"] * 3 + ["<f4"],
                      "offsets": [f.offset for f in msg.fields], "itemsize": msg.point_step})
    got = np.frombuffer(msg.data, dtype=dtype)
    assert len(got) == len(cloud) == msg.width
    for f in CLOUD_FIELDS:
        assert np.array_equal(got[f], cloud[f]), f


def test_the_training_set_example_writes_fixed_size_crops_with_class_and_pose(tmp_path):
    example = os.path.join(os.path.dirname(__file__), "..", "examples", "training_set.py")
    out = str(tmp_path / "train")
    subprocess.run([os.sys.executable, example, "--seed", "4", "--scans", "2", "--points", "256",
                    "--out", out], check=True, capture_output=True)
    data = np.load(out + ".npz")
    n = len(data["class_id"])
    assert n > 0
    assert data["points"].shape == (n, 256, 3) and data["points"].dtype == np.float32
    assert data["T_scanner_object"].shape == (n, 4, 4)
    assert set(data["class_id"]) <= set(range(1, 7))
    # Crops are centred on their object and within the crop radius (0.2 m).
    assert np.all(np.linalg.norm(data["points"], axis=2) < 0.2 + 1e-6)


def test_a_long_call_lets_other_python_threads_run(tmp_path):
    # With the GIL held for the whole mission, the other thread would stand still for all of it
    # (its longest pause about the call's length); released, it pauses only when the scheduler
    # gives its core to the scanner's threads (milliseconds).
    import threading
    import time
    scene = pipescan.load_scene(SCENE)
    running, gaps = True, []

    def ticker():
        last = time.perf_counter()
        while running:
            now = time.perf_counter()
            gaps.append(now - last)
            last = now

    thread = threading.Thread(target=ticker)
    thread.start()
    time.sleep(0.05)
    start = time.perf_counter()
    before = len(gaps)
    pipescan.run_mission(scene, MISSION, str(tmp_path / "m"), seed=3, scans=4)
    during = gaps[before:len(gaps)]
    call_s = time.perf_counter() - start
    running = False
    thread.join()
    assert call_s > 0.1, "the mission was too short to tell"
    assert len(during) > 100 and max(during) < call_s / 2, (max(during), call_s)


def test_a_closed_loop_from_python_writes_the_commands_bytes(tmp_path):
    # A small closed loop (level-0 database, 3 scans, P(Z|X) from 2 scans of one random
    # structure), once from Python and once by the command: the same metrics.json and report.
    run("views", "--level", "0", "--quiet", "--out", str(tmp_path / "db"))
    settings = dict(scans=3, calibration_structures=1, calibration_scans=2, seed=2)
    metrics = pipescan.closed_loop(str(tmp_path / "py"), db=str(tmp_path / "db"), **settings)
    run("closed-loop", "--out", str(tmp_path / "cli"), "--db", str(tmp_path / "db"), "--scans",
        "3", "--calibration-structures", "1", "--calibration-scans", "2", "--seed", "2",
        "--quiet")
    assert metrics == str(tmp_path / "py" / "metrics.json")
    for name in ("metrics.json", "report.md", "observations.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    with pytest.raises(pipescan.InputError, match="calibration_structures must be 1 to 20"):
        pipescan.closed_loop(str(tmp_path / "bad"), calibration_structures=0)
    assert not (tmp_path / "bad").exists()  # refused before anything is written
