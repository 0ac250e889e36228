"""`pipescan import rosbag` on bags written by another writer (python3-rosbag): another cloud
layout, a tf chain instead of odometry, and the bad bags a lab may hand it."""
import json
import os
import struct
import subprocess

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")
from geometry_msgs.msg import TransformStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import PointCloud2, PointField  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402
import genpy  # noqa: E402

EXE = os.environ.get("PIPESCAN_EXE", "pipescan")
T0 = 1700000000.0  # a recording's stamps are the vehicle's clock


def stamp(t):
    return genpy.Time.from_sec(T0 + t)


def transform(parent, child, t, xyz, yaw=0.0):
    m = TransformStamped()
    m.header.frame_id, m.child_frame_id, m.header.stamp = parent, child, stamp(t)
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = xyz
    m.transform.rotation.z, m.transform.rotation.w = np.sin(yaw / 2), np.cos(yaw / 2)
    return m


def cloud(t, points, fields=("x", "y", "z"), frame="laser", big_endian=False):
    """x y z float32, then an intensity as uint16 (another layout than pipescan's)."""
    m = PointCloud2()
    m.header.frame_id, m.header.stamp = frame, stamp(t)
    m.height, m.width = 1, len(points)
    offset = 0
    for name in fields:
        m.fields.append(PointField(name=name, offset=offset, datatype=PointField.FLOAT32, count=1))
        offset += 4
    m.fields.append(PointField(name="intensity", offset=offset, datatype=PointField.UINT16,
                               count=1))
    m.point_step = offset + 2
    m.row_step = m.point_step * m.width
    m.is_bigendian = big_endian
    order = ">" if big_endian else "<"
    m.data = b"".join(struct.pack(order + "f" * len(fields) + "H", *p[: len(fields)], int(p[3]))
                      for p in points)
    return m


POINTS = [(1.0, 0.5, 2.0, 100), (float("nan"), 0.0, 0.0, 7), (-1.0, 0.25, 3.0, 65535)]


def write_chain_bag(path, cloud_times=(1.0, 2.0), **cloud_kw):
    """world -> odom (static), odom -> base_link (moving at 0.5 m/s), base_link -> laser."""
    with rosbag.Bag(str(path), "w") as bag:
        static = TFMessage([transform("world", "odom", 0.0, (10, 0, 0)),
                            transform("base_link", "laser", 0.0, (0.5, 0, -0.2))])
        bag.write("/tf_static", static, stamp(0.0))
        for k in range(31):
            t = 0.1 * k
            bag.write("/tf", TFMessage([transform("odom", "base_link", t, (0.5 * t, 0, 2))]),
                      stamp(t))
        for t in cloud_times:
            bag.write("/velodyne_points", cloud(t, POINTS, **cloud_kw), stamp(t))


def pipescan(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def test_a_tf_chain_and_another_layout_become_a_mission_without_truth(tmp_path):
    write_chain_bag(tmp_path / "lab.bag")
    r = pipescan("import", "rosbag", str(tmp_path / "lab.bag"), "--out", str(tmp_path / "m"))
    assert r.returncode == 0, r.stderr
    manifest = json.load(open(tmp_path / "m" / "manifest.json"))
    assert manifest["ground_truth"] is False
    assert manifest["source"]["pose_source"] == "tf world -> base_link"
    assert len(manifest["scans"]) == 2
    side = json.load(open(tmp_path / "m" / "scans" / "scan-0001.json"))
    # At 2.0 s after the bag's first message: base_link at odom (1.0, 0, 2), odom at world
    # (10, 0, 0), the laser 0.5 m ahead and 0.2 m below: the chain composed and interpolated.
    assert side["t_start_s"] == pytest.approx(2.0, abs=1e-9)
    assert side["T_world_scanner_assumed"]["position_m"] == pytest.approx([11.5, 0, 1.8])
    assert side["T_body_scanner"]["position_m"] == pytest.approx([0.5, 0, -0.2])
    import pipescan as ps
    pts = ps.read_pcd(str(tmp_path / "m" / "scans" / "scan-0000.pcd"))
    assert len(pts) == 2  # the NaN point dropped
    assert pts["intensity"].tolist() == [100, 65535]  # uint16 read as a number, not as bytes
    assert pts["z"].tolist() == [2.0, 3.0]
    assert set(pts["label"].tolist()) == {0}  # unknown: a real scan
    nav = open(tmp_path / "m" / "navigation.csv").read().splitlines()
    assert nav[0].startswith("t,x,") and ",nan," in nav[1]
    assert len(nav) - 1 == 31


def test_a_big_endian_cloud_reads_the_same(tmp_path):
    write_chain_bag(tmp_path / "be.bag", big_endian=True)
    assert pipescan("import", "rosbag", str(tmp_path / "be.bag"), "--out",
                    str(tmp_path / "m")).returncode == 0
    import pipescan as ps
    pts = ps.read_pcd(str(tmp_path / "m" / "scans" / "scan-0000.pcd"))
    assert pts["x"].tolist() == [1.0, -1.0] and pts["intensity"].tolist() == [100, 65535]


def refused(tmp_path, bag, *extra, says):
    r = pipescan("import", "rosbag", str(bag), "--out", str(tmp_path / "out"), *extra)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert str(bag) in lines[0] or "--" in lines[0], lines[0]
    assert says in lines[0], lines[0]
    assert not (tmp_path / "out").exists()
    assert not any(p.name.endswith(".tmp-import") for p in tmp_path.iterdir())


def test_bad_bags_are_refused_with_one_line_and_nothing_written(tmp_path):
    (tmp_path / "text.bag").write_text("not a bag at all\n")
    refused(tmp_path, tmp_path / "text.bag", says="not a readable ROS 1 bag")
    write_chain_bag(tmp_path / "good.bag")
    data = (tmp_path / "good.bag").read_bytes()
    (tmp_path / "cut.bag").write_bytes(data[: len(data) // 2])
    refused(tmp_path, tmp_path / "cut.bag", says="")
    with rosbag.Bag(str(tmp_path / "empty.bag"), "w"):
        pass
    refused(tmp_path, tmp_path / "empty.bag", says="no messages")
    with rosbag.Bag(str(tmp_path / "nocloud.bag"), "w") as bag:
        bag.write("/tf", TFMessage([transform("odom", "base_link", 0.0, (0, 0, 0))]), stamp(0))
    refused(tmp_path, tmp_path / "nocloud.bag", says="no sensor_msgs/PointCloud2")
    refused(tmp_path, tmp_path / "good.bag", "--cloud-topic", "/lidar", says="--cloud-topic")
    write_chain_bag(tmp_path / "noz.bag", fields=("x", "y"))
    refused(tmp_path, tmp_path / "noz.bag", says="no field 'z'")
    # A cloud after the last pose: tf2 will not extrapolate.
    write_chain_bag(tmp_path / "late.bag", cloud_times=(1.0, 5.0))
    refused(tmp_path, tmp_path / "late.bag", says="stamp 1700000005")
    # The chain's middle link missing: a gap.
    with rosbag.Bag(str(tmp_path / "gap.bag"), "w") as bag:
        bag.write("/tf_static", TFMessage([transform("world", "odom", 0.0, (0, 0, 0)),
                                           transform("base_link", "laser", 0.0, (0, 0, 0))]),
                  stamp(0))
        bag.write("/velodyne_points", cloud(1.0, POINTS), stamp(1.0))
    refused(tmp_path, tmp_path / "gap.bag", "--tf-frames", "world,laser", says="--tf-frames")


def test_an_odometry_topic_poses_the_clouds_and_a_stamp_outside_it_is_refused(tmp_path):
    def odometry(t):
        m = Odometry()
        m.header.frame_id, m.child_frame_id, m.header.stamp = "odom", "base_link", stamp(t)
        m.pose.pose.position.x, m.pose.pose.orientation.w = t, 1.0
        return m

    for name, times in (("in.bag", (0.5,)), ("out.bag", (0.5, 9.0))):
        with rosbag.Bag(str(tmp_path / name), "w") as bag:
            bag.write("/tf_static", TFMessage([transform("base_link", "laser", 0, (0, 0, 0))]),
                      stamp(0))
            for k in range(11):
                bag.write("/odom", odometry(0.1 * k), stamp(0.1 * k))
            for t in times:
                bag.write("/points", cloud(t, POINTS), stamp(t))
    r = pipescan("import", "rosbag", str(tmp_path / "in.bag"), "--out", str(tmp_path / "m"))
    assert r.returncode == 0, r.stderr
    side = json.load(open(tmp_path / "m" / "scans" / "scan-0000.json"))
    assert side["T_world_scanner_assumed"]["position_m"] == pytest.approx([0.5, 0, 0])
    refused(tmp_path, tmp_path / "out.bag", says="stamp 1700000009")
