"""`import focustune` as a Python user uses it (README "Python"): devices, a map of ACE's
reference head localizing a real redkitchen photo given as an ndarray, features equal to the
command's, a small mapping run with progress, and bad input as focustune.Error with the
command's message. ctest runs this file (Python.Module); FOCUSTUNE_CLI names the command."""
import os
import subprocess
import tempfile

import numpy as np
import pytest
from PIL import Image

import focustune

SHARED = os.environ.get("FOCUSTUNE_SHARED", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
CLI = os.environ.get("FOCUSTUNE_CLI", "focustune")
SCENE = os.path.join(SHARED, "data", "7scenes_redkitchen")
HEAD = os.path.join(SHARED, "reference", "ace-xfeat-uniform", "head.pt")
WEIGHTS = os.path.join(SHARED, "weights", "xfeat", "xfeat.onnx")
FRAME = "frame-000100"


def need_shared():
    for p in (SCENE, HEAD, WEIGHTS):
        if not os.path.exists(p):
            pytest.skip("SHARED DATA MISSING: %s (set FOCUSTUNE_SHARED)" % p)


def rgb(path):
    return np.asarray(Image.open(path).convert("RGB"))


def pose_file(path):
    return np.loadtxt(path).reshape(4, 4)


def errors(estimate, truth):
    t_cm = 100 * np.linalg.norm(estimate[:3, 3] - truth[:3, 3])
    r = estimate[:3, :3].T @ truth[:3, :3]
    deg = np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1)))
    return t_cm, deg


@pytest.fixture(scope="module")
def workdir():
    with tempfile.TemporaryDirectory(prefix="focustune_py_") as d:
        yield d


@pytest.fixture(scope="module")
def ace_map(workdir):
    need_shared()
    out = os.path.join(workdir, "ace.map")
    subprocess.run([CLI, "import-ace", HEAD, out, "--weights", WEIGHTS], check=True, capture_output=True)
    return out


def test_version_and_devices():
    assert focustune.version().startswith("0.")
    devices = focustune.devices()
    assert len(devices) >= 1
    assert all(d["name"] and d["type"] for d in devices)


def test_localizes_a_redkitchen_photo_from_an_ndarray(ace_map):
    m = focustune.Map.load(ace_map)
    assert (m.heads, m.image_height, m.backbone, m.embedded_backbone) == (1, 480, "xfeat", True)
    loc = focustune.Localizer(m)  # the map's own weights: no other file
    pose = loc.localize(rgb(os.path.join(SCENE, "test", "rgb", FRAME + ".color.jpg")), (525.0, 525.0, 320.0, 240.0))
    assert pose.success and pose.inliers > 100
    assert pose.camera_to_world.shape == (4, 4)
    t_cm, deg = errors(pose.camera_to_world, pose_file(os.path.join(SCENE, "test", "poses", FRAME + ".pose.txt")))
    assert t_cm < 10 and deg < 5, (t_cm, deg)
    # A strided view (every other column of a wider array) is the same image.
    wide = np.repeat(rgb(os.path.join(SCENE, "test", "rgb", FRAME + ".color.jpg")), 2, axis=1)
    again = loc.localize(wide[:, ::2], (525.0, 525.0, 320.0, 240.0))
    np.testing.assert_array_equal(again.camera_to_world, pose.camera_to_world)
    # One head: the cluster selection has nothing to choose, every head runs either way.
    every = focustune.Localizer(m, top_clusters=0).localize(wide[:, ::2], (525.0, 525.0, 320.0, 240.0))
    np.testing.assert_array_equal(every.camera_to_world, pose.camera_to_world)


def test_pipeline_cache_folder_is_written_and_read_back(workdir, ace_map):
    folder = os.path.join(workdir, "pipeline_cache")
    grey = np.full((48, 64, 3), 128, np.uint8)
    for run in range(2):
        ctx = focustune.Context(pipeline_cache_dir=folder)
        assert ("none yet" if run == 0 else "loaded ") in ctx.pipeline_cache_status, ctx.pipeline_cache_status
        focustune.Localizer(focustune.Map.load(ace_map), context=ctx).localize(grey, (50.0, 50.0, 32.0, 24.0))
        ctx.save_pipeline_cache()
        del ctx
    assert len(os.listdir(folder)) == 1  # one device, driver and build: one file
    assert focustune.Context(pipeline_cache_dir="off").pipeline_cache_status == ""


def test_features_equal_the_command(workdir):
    need_shared()
    photo = os.path.join(SCENE, "test", "rgb", FRAME + ".color.jpg")
    f = focustune.features(rgb(photo), height=240, weights=WEIGHTS)
    assert f.dtype == np.float32 and f.shape == (64, 30, 40)
    out = os.path.join(workdir, "features.npy")
    subprocess.run([CLI, "features", photo, "--height", "240", "--weights", WEIGHTS, "--out", out], check=True,
                   capture_output=True)
    np.testing.assert_array_equal(f, np.load(out))


def test_maps_a_scene_with_the_command_settings(workdir):
    need_shared()
    out = os.path.join(workdir, "small.map")
    seen = {"fill": 0, "train": 0}

    def progress(phase, done, total):
        seen[phase] += 1
        assert done <= total

    stats = focustune.map_scene(os.path.join(SCENE, "train"), out, sfm=os.path.join(SCENE, "sfm"), progress=progress,
                                max_frames=8, height=120, buffer=4000, epochs=1, head_width=64, radius=2.5)
    assert stats["images"] == 8 and stats["iterations"] >= 1 and stats["map_bytes"] > 0
    assert seen["fill"] > 0 and seen["train"] > 0
    m = focustune.Map.load(out)
    assert (m.heads, m.image_height) == (1, 120)


def test_bad_input_raises_focustune_error_with_the_message(workdir, ace_map):
    with pytest.raises(focustune.Error) as e:
        focustune.Map.load("/nonexistent/scene.map")
    assert e.value.code == "io" and "/nonexistent/scene.map" in str(e.value)
    junk = os.path.join(workdir, "junk.map")
    with open(junk, "wb") as f:
        f.write(b"not a map at all, just bytes")
    with pytest.raises(focustune.Error) as e:
        focustune.Map.load(junk)
    assert e.value.code == "format" and "not a focustune map" in str(e.value)
    loc = focustune.Localizer(focustune.Map.load(ace_map))
    with pytest.raises(focustune.Error) as e:
        loc.localize(np.zeros((48, 64, 3), np.float32), (50, 50, 32, 24))
    assert e.value.code == "invalid_argument" and "uint8" in str(e.value)
    with pytest.raises(focustune.Error) as e:
        loc.localize(np.zeros((48, 64, 3), np.uint8), (float("nan"), 50, 32, 24))
    assert "intrinsics" in str(e.value)
    with pytest.raises(focustune.Error) as e:
        focustune.map_scene(os.path.join(SCENE, "train"), os.path.join(workdir, "x.map"), no_such_setting=1)
    assert "no_such_setting" in str(e.value)
    with pytest.raises(focustune.Error) as e:
        focustune.map_scene(os.path.join(SCENE, "train"), os.path.join(workdir, "x.map"), epochs="many")
    assert "--epochs takes a whole number" in str(e.value)
    assert not os.path.exists(os.path.join(workdir, "x.map"))
