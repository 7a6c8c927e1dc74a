# Every CAD face of NIST CTC-01 with its exact GAC: the cone of the whole face (every point of its
# relative interior, on the surface as the 1998 paper prescribes), computed by exact-cgal from
# the face's boundary (DESIGN.md §2, sweeps), then the fewest setups from those exact cones. The
# benchmark of docs/BENCHMARKS.md ("Exact face cones"); each feature's probe.face_cone_s in the
# report is the time of its face's cone. Swap in `accessibility: {plugin: discrete-gl, params:
# {resolution: 256}}` and `cone: {plugin: cubemap}` for the sampled cones it is compared with.
# Known gap: a few faces' exact cones are thinner than the candidate lattice's cells, so the
# cover is reported infeasible (see the report's warnings); candidates from the cones are to come.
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
setup_cover:   {plugin: exact, params: {time_limit_s: 60}}
candidates:    {resolution: 4}
blockers:      false
output:        {dir: out/exact-faces-ctc01, images: false, raster_resolution: 64}
