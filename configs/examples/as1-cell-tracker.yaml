# The CAx-IF AS1 assembly as a fixture on a table in a measuring cell, planned as a tracker crew
# would: the tracker stands on the floor (a floor region, the head 1.0 to 1.8 m above it), its
# tripod and body (a 350 mm cylinder up to the head) may meet neither the table, the crate, the
# column nor the operators' aisle; its head turns from -60° to +77° in elevation and measures
# from 0.6 m to 20 m; six floor nests serve as reference points, and the stations must share at
# least four of them to be tied into one frame. Each target's uncertainty is reported from its
# station and in the registered network; among the fewest stations, those with the smallest worst
# target uncertainty are chosen (docs/calibration.md: Registration, Uncertainty, Where a
# tracker can stand).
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
output:        {dir: out/as1-cell-tracker}
