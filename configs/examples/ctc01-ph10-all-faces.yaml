# Every CAD face of NIST CTC-01 as a feature (3 points each), planned for a PH10-like head: the
# benchmark of docs/BENCHMARKS.md ("bent probes"). The report's timings_s splits the run by stage.
task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: ../../data/nist_ctc01.stl, role: workpiece}
features:
  - {all_faces: true, samples: 3}
probe:
  plugin: articulating-head
  params: {stylus_length: 30, ball_radius: 1, head_radius: 5, a_range: [0, 105], b_range: [-180, 180], step_deg: 7.5,
           samples: 10, threads: 2}
accessibility: {plugin: embree, params: {resolution: 32}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: exact, params: {time_limit_s: 60}}
candidates:    {resolution: 4}
blockers:      false
output:        {dir: out/ctc01-ph10-all-faces, images: false}
