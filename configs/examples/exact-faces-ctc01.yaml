# Every CAD face of NIST CTC-01 with its exact GAC: the cone of the whole face (every point of its
# relative interior, on the surface as the 1998 paper prescribes), computed by exact-cgal from
# the face's boundary (docs/design.md §2, sweeps), then the fewest setups from those exact cones.
# Candidate setups: the resolution-4 lattice, plus directions sampled from each cone that no
# lattice direction falls in (the report's candidates.from_cones). About 5 minutes on 2 cores;
# docs/BENCHMARKS.md ("Exact face cones") has the figures, and
# configs/examples/bench-exact-faces-ctc01.yaml times each face against discrete-gl at N = 256.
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
