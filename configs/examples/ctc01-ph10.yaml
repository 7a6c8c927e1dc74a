# NIST CTC-01 inspected with a PH10-like indexed articulating head: a 30 mm stylus with a Ø2 mm
# ball on a head of radius 5 mm, indexed in 7.5° steps (A 0-105°, B ±180°). For each feature the
# probe computes D1 (tip directions with a free 30 mm tip segment) and D2 (ram directions from
# which some D1 tip works); the planner then picks the fewest setups (ram directions v2), and
# within them the fewest head orientations, and checks every PIP exactly.
# Face ids: `vantage faces data/nist_ctc01.stl`.
task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: ../../data/nist_ctc01.stl, role: workpiece}
features:
  - {name: top, face: 3, samples: 5}            # the plate's top face (z = 0)
  - {name: bottom, face: 68, samples: 5}        # the underside of the plate (z = -50)
  - {name: side, face: 48, samples: 3}          # the -X end face
  - {name: lug-hole, face: 77, samples: 4}      # the bore of a corner lug
  - {name: boss, face: 20, samples: 4}
probe:
  plugin: articulating-head
  params: {stylus_length: 30, ball_radius: 1, head_radius: 5, a_range: [0, 105], b_range: [-180, 180], step_deg: 7.5, threads: 2}
accessibility: {plugin: embree, params: {resolution: 32}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: exact}
candidates:    {resolution: 4}
output:        {dir: out/ctc01-ph10}
