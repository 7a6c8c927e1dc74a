# `vantage bench configs/examples/bench-as1-cell.yaml`: the AS1 cell's tracker plan (as1-cell-tracker.yaml) with
# each visibility backend on the plan's 2,907 floor positions (fcl-rays the reference), each
# set-cover solver on its visibility matrix, and each mesh loader on the assembly's STL.
task: calibration
units: mm
scene:
  bodies:
    - {name: as1, mesh: ../../data/occt_as1_assembly.stl, role: fixture, split: true}
    - {name: table, box: {min: [-160, -150, -754], max: [340, 300, -4]}, role: fixture}
    - {name: crate, box: {min: [700, -900, -754], max: [1100, -500, -154]}, role: obstacle}
    - {name: column, cylinder: {from: [-900, 900, -754], to: [-900, 900, 2500], radius: 200}, role: obstacle}
    - {name: aisle, box: {min: [-1400, -1300, -754], max: [1600, -1000, 1500]}, role: keep_out}
targets:
  - {name: plate-front, point: [90, 8, 20], normal: [0, 0, 1], acceptance_deg: 80}
  - {name: plate-back, point: [90, 142, 20], normal: [0, 0, 1], acceptance_deg: 80}
  - {name: plate-middle, point: [90, 75, 20], normal: [0, 0, 1], acceptance_deg: 80}
  - {name: plate-corner, point: [176, 4, 20], normal: [0, 0, 1], acceptance_deg: 80}
  - {name: rod-top, point: [90, 75, 65], normal: [0, 0, 1], acceptance_deg: 80}
  - {name: plate-edge-left, point: [0, 75, 10], normal: [-1, 0, 0], acceptance_deg: 60}
  - {name: plate-edge-right, point: [180, 75, 10], normal: [1, 0, 0], acceptance_deg: 60}
  - {name: plate-edge-front, point: [90, 0, 10], normal: [0, -1, 0], acceptance_deg: 60}
references:                 # floor nests in the corners, wall nests at head height
  - {name: floor-sw, point: [-1250, -950, -754], normal: [0, 0, 1], acceptance_deg: 75}
  - {name: floor-se, point: [1450, -950, -754], normal: [0, 0, 1], acceptance_deg: 75}
  - {name: floor-ne, point: [1450, 1300, -754], normal: [0, 0, 1], acceptance_deg: 75}
  - {name: floor-nw, point: [-1250, 1300, -754], normal: [0, 0, 1], acceptance_deg: 75}
  - {name: wall-w, point: [-1600, 100, 600], normal: [1, 0, 0], acceptance_deg: 75}
  - {name: wall-e, point: [1800, 100, 400], normal: [-1, 0, 0], acceptance_deg: 75}
  - {name: wall-n, point: [100, 1650, 800], normal: [0, -1, 0], acceptance_deg: 75}
  - {name: column, point: [-900, 700, 300], normal: [0, -1, 0], acceptance_deg: 75}
registration: {shared_points: 4}
uncertainty: {minimize: true}
instrument: {min_range: 600, max_range: 20000, elevation_deg: [-60, 77], body_radius: 350}
observation_space:
  floor: {box: {min: [-1300, -1200], max: [1500, 1350]}, z: -754, heights: [1000, 1800]}
  spacing: 100
visibility:    {plugin: embree-rays}
station_cover: {plugin: exact}
bench:
  visibility: [{plugin: fcl-rays}, {plugin: embree-rays}, {plugin: sst}]
  reference: fcl-rays
  solvers: [{plugin: greedy}, {plugin: exhaustive}, {plugin: exact}]
  loaders: [{plugin: mesh-assimp}]
  runs: 3
  warmup: 1
output:        {dir: out/bench-as1-cell}
