# `vantage bench configs/examples/bench-exact-ctc01.yaml`: exact point cones (exact-cgal) of
# CTC-01 against the discrete backends at N = 256, in the same run: time per point, and how far
# each discrete cone is from the exact one (pixels compared at the listed resolution; every
# discrete cone is also checked exactly by plugins/exact-cgal/tests/test_exact.cpp).
task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: ../../data/nist_ctc01.stl, role: workpiece}
features:
  - {name: top, face: 3, samples: 4}
  - {name: bottom, face: 68, samples: 4}
  - {name: lug-hole, face: 77, samples: 4}
probe:         {plugin: straight, params: {offset: 1}}
accessibility: {plugin: exact-cgal}
cone:          {plugin: spherical-polygon}
bench:
  backends:
    - {plugin: exact-cgal}
    - {plugin: discrete-gl, params: {policy: center}}
    - {plugin: discrete-gl, params: {policy: pessimistic}}
    - {plugin: discrete-gl, params: {policy: optimistic}}
    - {plugin: embree}
  resolutions: [256]
  runs: 1
  warmup: 0
  reference: exact-cgal
output: {dir: out/bench-exact-ctc01}
