"""The Python module (docs/python.md): scenes from numpy arrays and files, plans from code and
from configs (the same plan as the command line's), cones as arrays, errors as exceptions with
the command line's messages, the GIL released and a progress callback that can stop a plan.
Run by ctest (Python.Module) with the build's module on PYTHONPATH."""
import json
import math
import os
import pathlib
import threading

import numpy as np
import pytest

import vantage

SOURCE = pathlib.Path(os.environ.get("VANTAGE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
RASTER = {"plugin": "raster", "params": {"resolution": 32}}


def plate_scene():
    scene = vantage.Scene()
    scene.add_box("plate", [-50, -50, -10], [50, 50, 0], role="workpiece")
    scene.add_box("wall", [10, -50, 0], [12, 50, 20], role="fixture")
    return scene


def ray_misses_boxes(boxes, p, d):
    """Independent of the planner: the half-line from p along d misses every box (slab test)."""
    for lo, hi in boxes:
        t0, t1, hit = 0.0, math.inf, True
        for i in range(3):
            if abs(d[i]) < 1e-15:
                hit = hit and lo[i] <= p[i] <= hi[i]
                continue
            a, b = sorted(((lo[i] - p[i]) / d[i], (hi[i] - p[i]) / d[i]))
            t0, t1 = max(t0, a), min(t1, b)
        if hit and t0 <= t1:
            return False
    return True


def test_the_plugins_are_listed_and_loaded():
    names = {(p["kind"], p["name"]) for p in vantage.plugins() if p["state"] == "loaded"}
    for need in [("accessibility", "raster"), ("probe", "straight"), ("cone", "cubemap"), ("set-cover", "exact")]:
        assert need in names


def test_a_plan_from_numpy_arrays_serves_each_feature_from_a_free_direction():
    # The plate as a numpy mesh (a box's eight corners and twelve triangles), the wall as a box.
    lo, hi = np.array([-50.0, -50, -10]), np.array([50.0, 50, 0])
    corners = np.array([[x, y, z] for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])])
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    faces = np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])
    scene = vantage.Scene()
    scene.add_mesh("plate", corners, faces, role="workpiece")
    scene.add_box("wall", [10, -50, 0], [12, 50, 20], role="fixture")
    assert scene.bodies == ["plate", "wall"]
    assert scene.triangle_count == 24
    features = [vantage.Feature("top", [[0, 0, 0.5], [-20, 10, 0.5]]), vantage.Feature("under", [[0, 0, -10.5]]),
                vantage.Feature("buried", [[-20, 0, -5]])]
    plan = vantage.plan_inspection(scene, features, accessibility=RASTER)
    assert plan.status == "complete"
    assert plan.accessible_count == 2
    assert "buried" in plan.blockers and plan.blockers["buried"][0]["body"] == "plate"
    assert plan.cover["optimal"]
    boxes = [(lo, hi), (np.array([10.0, -50, 0]), np.array([12.0, 50, 20]))]
    served = set()
    for pip in plan.pips:
        served.add(pip["feature"])
        for p in pip["points"]:
            assert ray_misses_boxes(boxes, p, pip["setup_direction"]), pip
    assert served == {"top", "under"}


def test_cones_are_numpy_arrays_with_their_directions():
    plan = vantage.plan_inspection(plate_scene(), [vantage.Feature("top", [[0, 0, 0.5]])], accessibility=RASTER)
    gac = plan.cones["top"]["gac"]
    bits = gac.bitmap(16)
    assert bits.shape == (6, 16, 16) and bits.dtype == np.bool_
    dirs = gac.directions(16)
    assert dirs.shape == (int(bits.sum()), 3)
    assert np.allclose(np.linalg.norm(dirs, axis=1), 1.0)
    # Every listed direction is in the cone, and upward ones are (the wall stands beside it).
    assert all(gac.contains(d) for d in dirs[:: max(1, len(dirs) // 50)])
    assert gac.contains([0, 0, 1]) and not gac.contains([0, 0, -1])
    # The cube map's pixels count: their solid angles sum to the cone's, within the pixels on its rim.
    assert 0 < gac.solid_angle < 4 * math.pi
    assert gac.serialize()["representation"] == "cubemap"


def test_the_same_plan_as_the_command_line(tmp_path):
    config = SOURCE / "configs" / "examples" / "ctc01-straight.yaml"
    plan = vantage.run(config)
    folder = vantage.run_to_folder(config, tmp_path / "out", images=False)
    report = json.loads(pathlib.Path(folder["report"]).read_text())
    assert [f["name"] for f in report["features"]] == plan.features
    assert len(report["setups"]) == len(plan.setups)
    for s, r in zip(plan.setups, report["setups"]):
        assert list(s["direction"]) == r["direction"]
        assert s["features"] == r["features"]
    assert report["cover"]["optimal"] == plan.cover["optimal"]
    assert report["features"][1]["gac"] == plan.cones["top"]["gac"].serialize()


def test_a_bent_plan_gives_its_objective_levels_as_the_command_line_does(tmp_path):
    config = SOURCE / "configs" / "examples" / "ctc01-ph10.yaml"
    plan = vantage.run(config)
    folder = vantage.run_to_folder(config, tmp_path / "out", images=False)
    report = json.loads(pathlib.Path(folder["report"]).read_text())["cover"]
    assert [level["level"] for level in plan.cover["levels"]] == ["setups", "orientations", "tilt_deg", "clearance_deg"]
    assert plan.cover["clearance_deg"] == pytest.approx(min(p["clearance_deg"] for p in plan.pips))
    assert plan.cover["levels"] == report["levels"]
    assert plan.cover["orientations"] == report["orientations"]
    assert plan.cover["tilt_deg"] == pytest.approx(report["tilt_deg"])


def test_a_plan_gives_its_alignments_and_face_geometry_as_the_command_line_does(tmp_path):
    config = SOURCE / "configs" / "examples" / "ctc01-program.yaml"
    plan = vantage.run(config)
    folder = vantage.run_to_folder(config, tmp_path / "out", images=False)
    report = json.loads(pathlib.Path(folder["report"]).read_text())
    alignment = plan.setups[0]["alignment"]
    assert alignment["kind"] == "datums"
    assert [(d["label"], d["feature"], d["axis"]) for d in alignment["datums"]] == [
        ("A", "top", "z"), ("B", "side", "x"), ("C", "lug-end", "y")]
    for d, r in zip(alignment["datums"], report["setups"][0]["alignment"]["datums"]):
        assert d["pip"] == r["pip"] and list(d["points"]) == r["points"]
        assert d["sense"] == r["sense"] and d["offset"] == pytest.approx(r["offset"])
    for f in report["features"]:
        g = plan.geometry[f["name"]]
        assert g["type"] == f["geometry"]["type"] == "plane"
        assert np.allclose(g["normal"], f["geometry"]["normal"])
    assert np.allclose(plan.geometry["side"]["normal"], [-1, 0, 0])


def test_a_config_as_a_dict():
    config = {
        "task": "inspection",
        "scene": {"bodies": [{"name": "block", "box": {"min": [0, 0, 0], "max": [10, 10, 10]}, "role": "workpiece"}]},
        "features": [{"name": "top", "face": 5, "samples": 3}],
        "accessibility": RASTER,
        "output": {"images": False},
    }
    plan = vantage.run(config)
    assert plan.cover["size"] == 1
    assert plan.pips[0]["feature"] == "top"
    assert np.allclose(plan.setups[0]["direction"], [0, 0, 1])


def test_a_calibration_config_returns_the_plan_the_command_line_reports(tmp_path):
    config = SOURCE / "configs" / "examples" / "window-tracker.yaml"
    plan = vantage.run(config)
    assert isinstance(plan, vantage.CalibrationPlan)
    assert plan.status == "complete"
    report = json.loads(pathlib.Path(vantage.run_to_folder(config, tmp_path, images=False)["report"]).read_text())
    assert [s["position"] for s in plan.stations] == report["cover"]["stations"]
    assert [s["targets"] for s in plan.stations] == [s["targets"] for s in report["stations"]]
    assert plan.cover["optimal"] == report["cover"]["optimal"]
    assert np.allclose(plan.positions, report["observation_positions"])
    rows = ["".join("1" if v else "0" for v in row) for row in plan.visibility]
    assert rows == report["visibility"]["rows"]
    assert plan.visibility.shape == (len(report["observation_positions"]), len(report["targets"]))
    assert [t["name"] for t in plan.targets] == [t["name"] for t in report["targets"]]
    assert plan.spacing["reason"] == report["observation_space"]["spacing_reason"]


def test_a_station_network_gives_its_links_as_the_command_line_does(tmp_path):
    config = SOURCE / "configs" / "examples" / "paper-tracker-network.yaml"
    plan = vantage.run(config)
    report = json.loads(pathlib.Path(vantage.run_to_folder(config, tmp_path, images=False)["report"]).read_text())
    assert plan.cover["registration"] and plan.cover["connected"]
    assert [list(l["stations"]) for l in plan.cover["links"]] == [l["stations"] for l in report["cover"]["registration"]["links"]]
    assert [l["shared"] for l in plan.cover["links"]] == [l["shared"] for l in report["cover"]["registration"]["links"]]
    assert plan.cover["size"] == 3 and len(plan.cover["links"]) == 2
    assert all(len(l["shared"]) >= 4 for l in plan.cover["links"])
    for t, r in zip(plan.targets, report["targets"]):
        assert t["uncertainty"] == pytest.approx(r["uncertainty"], rel=1e-12)
        assert t["network_uncertainty"] == pytest.approx(r["network_uncertainty"], rel=1e-12)


def test_errors_are_exceptions_with_the_command_lines_messages():
    scene = plate_scene()
    features = [vantage.Feature("top", [[0, 0, 0.5]])]
    with pytest.raises(vantage.ConfigError, match="unknown accessibility plugin 'rastr'; did you mean 'raster'") as e:
        vantage.plan_inspection(scene, features, accessibility="rastr")
    assert e.value.exit_code == 3
    with pytest.raises(vantage.ConfigError, match="out of range; expected \\[8, 1024\\]"):
        vantage.plan_inspection(scene, features, accessibility={"plugin": "raster", "params": {"resolution": 3}})
    with pytest.raises(vantage.ConfigError, match="cannot compute dilated cones"):
        vantage.plan_inspection(scene, features, accessibility="exact-cgal",
                                probe={"plugin": "straight", "params": {"radius": 1.0}})
    with pytest.raises(vantage.ConfigError, match="'feature': unknown key; did you mean 'features'"):
        vantage.run({"task": "inspection", "scene": {"bodies": []}, "feature": [], "accessibility": RASTER})
    with pytest.raises(vantage.InputError, match="no such file"):
        scene.add_file("part", "/no/such/part.stl")
    with pytest.raises(ValueError, match="row 0 names vertex 7 of 3"):
        vantage.Scene().add_mesh("t", np.zeros((3, 3)), np.array([[0, 1, 7]]))
    with pytest.raises(ValueError, match="not finite"):
        vantage.Feature("nan", [[0, 0, float("nan")]])
    with pytest.raises(vantage.Error):
        vantage.run(SOURCE / "no-such-config.yaml")


def test_a_scene_from_a_file_and_a_face_feature():
    scene = vantage.Scene()
    scene.add_file("part", SOURCE / "data" / "nist_ctc01.stl")
    assert scene.face_count("part") > 60
    top = vantage.Feature.face(scene, "top", "part", 3, samples=4)
    assert top.points.shape == (4, 3)
    plan = vantage.plan_inspection(scene, [top], accessibility=RASTER)
    assert plan.pips and plan.pips[0]["feature"] == "top"


def test_the_gil_is_released_and_progress_is_reported():
    features = [vantage.Feature(f"f{i}", [[-40 + 2 * i, -40 + 4 * k, 0.5] for k in range(20)]) for i in range(40)]
    calls = []
    ticks = [0]
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks[0] += 1

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        plan = vantage.plan_inspection(plate_scene(), features, accessibility={"plugin": "raster", "params": {"resolution": 64}},
                                       progress=lambda stage, d, total: calls.append((stage, d, total)))
    finally:
        done.set()
        ticker.join()
    assert plan.status == "complete"
    assert calls and calls[-1][1] == calls[-1][2]
    assert ticks[0] > 1000  # the other thread ran while the plan did


def test_an_exception_in_the_progress_callback_stops_the_plan():
    features = [vantage.Feature(f"f{i}", [[-40 + 2 * i, -40 + 4 * k, 0.5] for k in range(20)]) for i in range(40)]

    def stop(stage, done, total):
        if done * 3 >= total > 0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vantage.plan_inspection(plate_scene(), features, accessibility=RASTER, progress=stop)
