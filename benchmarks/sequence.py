#!/usr/bin/env python3
"""The measurement sequence benchmark (docs/BENCHMARKS.md, "Sequencing"): each part's plan
sequenced three ways — optimised, nearest neighbour, the plan's feature order — with the
estimated cycle time, its parts, the lower bound's gap and the planning time of each stage.

Usage: benchmarks/sequence.py [build/bin/vantage] [--quick]
Writes its configs and outputs under a temporary folder; prints a Markdown table.
"""
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = ROOT / "data"

TEMPLATE = """task: inspection
units: mm
scene:
  bodies:
    - {{name: part, mesh: {mesh}, role: workpiece}}
features:
  - {{all_faces: true, samples: {samples}}}
{probe}
accessibility: {{plugin: embree, params: {{resolution: 32}}}}
cone:          {{plugin: cubemap}}
setup_cover:   {{plugin: exact, params: {{time_limit_s: 60}}}}
setups:        {{from: stable}}
blockers:      false
sequence:      {{method: {method}}}
output:        {{dir: {out}, images: false}}
"""

STRAIGHT = "probe:         {plugin: straight, params: {offset: 2, radius: 1, near: 1, far: 60}}"
BENT = """probe:
  plugin: articulating-head
  params: {stylus_length: 30, ball_radius: 1, head_radius: 5, a_range: [0, 105], b_range: [-180, 180], step_deg: 7.5,
           samples: 10, threads: 2}"""

CASES = [
    ("CTC-01, straight", STRAIGHT, DATA / "nist_ctc01.stl", 3),
    ("FTC-10, straight", STRAIGHT, DATA / "nist_ftc10.stl", 3),
    ("CTC-01, PH10-like head", BENT, DATA / "nist_ctc01.stl", 3),
]
METHODS = ["optimised", "nearest_neighbour", "feature_order"]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    vantage = pathlib.Path(args[0]) if args else ROOT / "build/bin/vantage"
    cases = CASES[:1] if "--quick" in sys.argv else CASES
    print("| part | sequence | setups | points | cycle (s) | moves (s) | indexes (s) | probing (s) | bound (s) | gap | sequencing (s) | plan total (s) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, probe, mesh, samples in cases:
            for method in METHODS:
                out = pathlib.Path(tmp) / f"{len(name)}-{method}"
                config = pathlib.Path(tmp) / f"{out.name}.yaml"
                config.write_text(TEMPLATE.format(mesh=mesh, samples=samples, probe=probe, method=method, out=out))
                run = subprocess.run([str(vantage), "run", str(config), "--quiet", "--no-images"], capture_output=True, text=True)
                if run.returncode not in (0, 6):
                    sys.exit(f"{name} / {method}: vantage exited {run.returncode}\n{run.stderr}")
                r = json.loads((out / "report.json").read_text())
                c, seq = r["cycle_time_s"], r["sequence"]
                points = sum(s["points"] for s in seq["setups"])
                print(f"| {name} | {method} | {len(r['setups'])} | {points} | {c['total']:.1f} | {c['moves']:.1f} | "
                      f"{c['index_changes']:.1f} | {c['probing']:.1f} | {seq['lower_bound_s']:.1f} | {100 * seq['gap']:.1f} % | "
                      f"{r['timings_s']['sequence']:.2f} | {r['timings_s']['total']:.1f} |", flush=True)


if __name__ == "__main__":
    main()
