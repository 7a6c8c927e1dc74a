#!/usr/bin/env python3
"""Compares two accessibility backends on NIST CTC-01 and plots one feature's cone.

    PYTHONPATH=build/python python3 docs/examples/compare_backends.py [--out cones.png]

Plans the same five features with `raster` (our CPU rasterizer) and `discrete-gl` (OpenGL
through OSMesa), both pessimistic at N = 32, prints each feature's cone in both and how many
pixels they disagree on, and draws the top face's cone of each as a longitude-latitude map.
"""
import argparse
import pathlib
import time

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import vantage

HERE = pathlib.Path(__file__).resolve().parent
PART = HERE.parents[1] / "data" / "nist_ctc01.stl"


def plan_with(backend, scene, features):
    start = time.perf_counter()
    plan = vantage.plan_inspection(scene, features,
                                   accessibility={"plugin": backend, "params": {"resolution": 32, "policy": "pessimistic"}})
    return plan, time.perf_counter() - start


def lon_lat(directions):
    return np.degrees(np.arctan2(directions[:, 1], directions[:, 0])), np.degrees(np.arcsin(np.clip(directions[:, 2], -1, 1)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="compare_backends.png", help="the picture to write")
    args = parser.parse_args()

    scene = vantage.Scene()
    scene.add_file("part", PART)
    features = [vantage.Feature("above", [[10, 20, 160]])] + [
        vantage.Feature.face(scene, name, "part", face, samples=4)
        for name, face in (("top", 3), ("bottom", 68), ("side", 48), ("lug-hole", 77))]

    plans = {name: plan_with(name, scene, features) for name in ("raster", "discrete-gl")}
    print(f"{'feature':10} {'raster sr':>10} {'discrete-gl sr':>15} {'pixels differ':>14}")
    for f in plans["raster"][0].features:
        a, b = (plans[name][0].cones[f]["gac"] for name in plans)
        differ = int(np.count_nonzero(a.bitmap(32) != b.bitmap(32)))
        print(f"{f:10} {a.solid_angle:10.4f} {b.solid_angle:15.4f} {differ:14d}")
    for name, (plan, seconds) in plans.items():
        print(f"{name}: {plan.cover['size']} setups ({'optimal' if plan.cover['optimal'] else 'not proven'}), "
              f"{plan.accessible_count} of {len(plan.features)} features accessible, {seconds:.2f} s")

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (name, (plan, _)) in zip(axes, plans.items()):
        lon, lat = lon_lat(plan.cones["top"]["gac"].directions(32))
        ax.scatter(lon, lat, s=4)
        for setup in plan.setups:
            if "top" in setup["features"]:
                slon, slat = lon_lat(np.array([setup["direction"]]))
                ax.plot(slon, slat, "rx", markersize=10, label="setup")
        ax.set(title=f"top face, {name}", xlabel="longitude (deg)", xlim=(-180, 180), ylim=(-90, 90))
    axes[0].set_ylabel("latitude (deg)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=80)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
