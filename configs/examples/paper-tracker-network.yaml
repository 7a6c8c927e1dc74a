# The 2005 paper's eight-cube scene with the targets tilted apart: MT1 faces 26.6° towards -x and
# MT2 as far towards +x, each within ±25°, so that no position sees both and two stations are
# forced. Six floor nests (seen within ±35°) serve as reference points, and linked stations must
# share at least four of them, off one line. The two stations that see the targets share only
# the two middle nests, so the plan adds a third station between them that shares four with
# each: the report lists both links and their points, top.png draws them (docs/calibration.md,
# "Registration"). Without the registration section the plan has two stations and warns that
# nothing ties them together.
task: calibration
units: mm
scene:
  bodies:
    - {name: cube1, box: {min: [-210, -210, 340], max: [-90, -90, 460]}}
    - {name: cube2, box: {min: [90, -210, 440], max: [210, -90, 560]}}
    - {name: cube3, box: {min: [390, -210, 340], max: [510, -90, 460]}}
    - {name: cube4, box: {min: [-210, 90, 440], max: [-90, 210, 560]}}
    - {name: cube5, box: {min: [90, 90, 340], max: [210, 210, 460]}}
    - {name: cube6, box: {min: [390, 90, 440], max: [510, 210, 560]}}
    - {name: cube7, box: {min: [-110, -110, 700], max: [110, 110, 920]}}
    - {name: cube8, box: {min: [190, -110, 700], max: [410, 110, 920]}}
targets:
  - {name: MT1, point: [0, 0, 0], normal: [-0.5, 0, 1], acceptance_deg: 25}
  - {name: MT2, point: [300, 0, 0], normal: [0.5, 0, 1], acceptance_deg: 25}
references:
  - {name: nest-sw, point: [-700, -500, 0], normal: [0, 0, 1], acceptance_deg: 35}
  - {name: nest-nw, point: [-700, 500, 0], normal: [0, 0, 1], acceptance_deg: 35}
  - {name: nest-se, point: [1000, -500, 0], normal: [0, 0, 1], acceptance_deg: 35}
  - {name: nest-ne, point: [1000, 500, 0], normal: [0, 0, 1], acceptance_deg: 35}
  - {name: nest-s, point: [150, -600, 0], normal: [0, 0, 1], acceptance_deg: 35}
  - {name: nest-n, point: [150, 600, 0], normal: [0, 0, 1], acceptance_deg: 35}
registration: {shared_points: 4}
instrument: {min_range: 0, max_range: .inf}
observation_space:
  sphere: {center: [150, 0, 1500], radius: 400}
  spacing: 50
visibility:    {plugin: sst}
station_cover: {plugin: exact}
output:        {dir: out/paper-tracker-network}
