#!/usr/bin/env python3
"""The measurement sequence benchmark (docs/BENCHMARKS.md, "Sequencing"): each part's plan
sequenced three ways — optimised, nearest neighbour, the plan's feature order — with the
estimated cycle time, its parts, the lower bound's gap and the planning time of each stage.

Usage: benchmarks/sequence.py [build/bin/vantage] [--quick | --large]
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
sequence:      {{method: {method}{extra}}}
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
# Large setups (--large): 20 points a face, about 560 a setup, sequenced with the route of every
# pair worked out and over each point's 16 nearest (docs/planning.md, "Sequence and cycle time").
LARGE = [("CTC-01, straight, 20 a face", STRAIGHT, DATA / "nist_ctc01.stl", 20)]
ROUTES = [("optimised, every pair", ", all_pairs_up_to: 100000"), ("optimised, 16 nearest", ", all_pairs_up_to: 0")]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    vantage = pathlib.Path(args[0]) if args else ROOT / "build/bin/vantage"
    cases = CASES[:1] if "--quick" in sys.argv else LARGE if "--large" in sys.argv else CASES
    methods = ROUTES if "--large" in sys.argv else [(m, "") for m in METHODS]
    print("| part | sequence | setups | points | cycle (s) | moves (s) | indexes (s) | probing (s) | bound (s) | gap | sequencing (s) | plan total (s) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, probe, mesh, samples in cases:
            for k, (label, extra) in enumerate(methods):
                method = "optimised" if extra else label
                out = pathlib.Path(tmp) / f"{len(name)}-{k}"
                config = pathlib.Path(tmp) / f"{out.name}.yaml"
                config.write_text(TEMPLATE.format(mesh=mesh, samples=samples, probe=probe, method=method, extra=extra, out=out))
                run = subprocess.run([str(vantage), "run", str(config), "--quiet", "--no-images"], capture_output=True, text=True)
                if run.returncode not in (0, 6):
                    sys.exit(f"{name} / {label}: vantage exited {run.returncode}\n{run.stderr}")
                r = json.loads((out / "report.json").read_text())
                c, seq = r["cycle_time_s"], r["sequence"]
                points = sum(s["points"] for s in seq["setups"])
                print(f"| {name} | {label} | {len(r['setups'])} | {points} | {c['total']:.1f} | {c['moves']:.1f} | "
                      f"{c['index_changes']:.1f} | {c['probing']:.1f} | {seq['lower_bound_s']:.1f} | {100 * seq['gap']:.1f} % | "
                      f"{r['timings_s']['sequence']:.2f} | {r['timings_s']['total']:.1f} |", flush=True)


if __name__ == "__main__":
    main()
