# NIST CTC-01 with a PH10-like articulating head (ctc01-ph10.yaml), every PIP's approach checked:
# the whole assembly (ball, stylus, head, ram) moved by ompl-approach from a safe start, with its
# orientation held, onto each point along the surface normal and back off it. Orientations
# whose approach collides are dropped and the cover re-solved. The `bench` section makes
# `vantage bench` time the job's verifications planner by planner (docs/BENCHMARKS.md); `vantage
# run` ignores it.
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
approach:      {plugin: ompl-approach, params: {planner: RRTConnect, time_limit_s: 1, approach_distance: 2, retract_distance: 2}}
bench:         {planners: [RRTConnect, RRT, RRTstar, BITstar, KPIECE1, EST, PRM], runs: 3, time_limit_s: 0.5}
output:        {dir: out/ctc01-ph10-approach}
