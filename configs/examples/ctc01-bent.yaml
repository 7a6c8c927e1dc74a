# NIST CTC-01 with a bent probe: a 20 mm tip segment at any angle to the ram (a cranked stylus
# held by a fixed quill). D1 holds the tip directions whose 20 mm segment is free; D2 the ram
# directions from which some of them works. The planner picks tip directions from a 4x4 cube-map
# lattice and the features' own D1 samples.
task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: ../../data/nist_ctc01.stl, role: workpiece}
features:
  - {name: top, face: 3, samples: 5}
  - {name: bottom, face: 68, samples: 5}
  - {name: side, face: 48, samples: 3}
  - {name: lug-hole, face: 77, samples: 4}
probe:         {plugin: bent, params: {tip_length: 20, ball_radius: 1, samples: 10, threads: 2}}
accessibility: {plugin: embree, params: {resolution: 32}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: exact}
candidates:    {resolution: 4}
output:        {dir: out/ctc01-bent}
