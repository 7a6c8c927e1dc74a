# One target seen only through a 1.6 mm window in a fixture plate (one closed body): the
# observation space above the plate is sampled at the paper's bound, derived from the smallest
# gap of the obstacles' images in the target's screen space, here the window itself (a hole of
# one body's image). A coarser lattice (an eighth of the space, 5 mm) steps over the window.
task: calibration
units: mm
scene:
  bodies:
    - {name: plate, mesh: meshes/window-plate.off, role: fixture}
targets:
  - {name: MT1, point: [0, 0, 0], normal: [0, 0, 1], acceptance_deg: 60}
instrument: {min_range: 0, max_range: .inf}
observation_space:
  sphere: {center: [0, 0, 1000], radius: 20}
  spacing: auto
  max_positions: 200000
visibility:    {plugin: embree-rays}
station_cover: {plugin: exact}
output:        {dir: out/window-tracker}
