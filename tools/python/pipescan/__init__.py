"""pipescan from Python: synthetic laser scans of subsea pipe structures and their recognition.

    import pipescan
    scene = pipescan.load_scene(pipescan.data_file("scenes/test-structure.yaml"))
    cloud, info = pipescan.scan(scene, from_=(1.0, -2.5, 1.6), look_at=(0.0, 0.0, 0.6))
    cloud["x"], cloud["label"]   # numpy structured array, the PCD's fields

Clouds are numpy structured arrays of `point_dtype` (x y z intensity label instance line t gx
gy gz: metres, seconds, the labels of Table 1). Errors in what you pass raise InputError (a
ValueError) with the command's one-line message.
"""
import os as _os

import numpy as _np

from ._pipescan import (  # noqa: F401
    Database,
    InputError,
    Scene,
    __version__,
    build_database,
    classify,
    closed_loop,
    describe,
    ijcbb,
    load_database,
    load_scene,
    point_dtype,
    random_scene_yaml,
    read_pcd,
    recognize,
    run_mission,
    scan,
)
from . import _pipescan

_DATA = _os.environ.get("PIPESCAN_DATA_DIR") or _pipescan._data_dir()


def data_file(relative):
    """A file shipped with pipescan (models/, scenes/), by its path in the repository."""
    return _os.path.join(_DATA, relative)


def random_scene(seed, objects=10, path=None):
    """`pipescan scene random --seed SEED`: written to `path` (or beside nothing, in memory
    through a temporary file) and loaded."""
    import tempfile

    text = random_scene_yaml(seed, objects)
    if path is not None:
        with open(path, "w") as f:
            f.write(text)
        return load_scene(path)
    with tempfile.TemporaryDirectory() as d:
        p = _os.path.join(d, f"random-{seed}.yaml")
        with open(p, "w") as f:
            f.write(text)
        return load_scene(p)


def as_cloud(array):
    """Any structured array with at least x, y, z fields as a pipescan cloud (missing fields
    0), without a copy when it already is one."""
    array = _np.asarray(array)
    if array.dtype == point_dtype and array.flags.c_contiguous:
        return array
    if array.dtype.names is None or not {"x", "y", "z"} <= set(array.dtype.names):
        raise InputError("a cloud needs a structured array with x, y and z fields")
    out = _np.zeros(array.shape[0], dtype=point_dtype)
    for name in point_dtype.names:
        if name in array.dtype.names:
            out[name] = array[name]
    return out


def write_pcd(path, cloud):
    """Writes a cloud as a binary PCD (atomically), any structured array with x, y, z."""
    _pipescan._write_pcd(path, as_cloud(cloud))


def mission_scans(mission_dir):
    """Iterates a mission folder's scans in order: (cloud, sidecar dict) per scan."""
    import json

    for index, stem, cloud, sidecar in _pipescan._mission_scans(mission_dir):
        with open(sidecar) as f:
            meta = json.load(f)
        meta["stem"], meta["index"] = stem, index
        yield read_pcd(cloud), meta
