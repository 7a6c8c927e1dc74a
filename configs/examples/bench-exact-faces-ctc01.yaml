# `vantage bench configs/examples/bench-exact-faces-ctc01.yaml`: exact cones of every CAD face of
# NIST CTC-01 (exact-cgal: each face's cone of its whole relative interior, one face per call,
# and the exact cones of the faces' sampled points) against discrete-gl's sampled cones at
# N = 256 in the same run. Compared rasterized at N = 256, with exact-cgal as the reference.
# Takes about 8 minutes on 2 cores (docs/BENCHMARKS.md, "Exact face cones").
task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: ../../data/nist_ctc01.stl, role: workpiece}
features:
  - {all_faces: true, samples: 3}
probe:         {plugin: straight}
accessibility: {plugin: exact-cgal}
cone:          {plugin: spherical-polygon}
bench:
  backends:
    - {plugin: exact-cgal}
    - {plugin: discrete-gl, params: {policy: center}}
    - {plugin: discrete-gl, params: {policy: pessimistic}}
  resolutions: [256]
  runs: 1
  warmup: 1
  reference: exact-cgal
  faces: true
output: {dir: out/bench-exact-faces-ctc01}
