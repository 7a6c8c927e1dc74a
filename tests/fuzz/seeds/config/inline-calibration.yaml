task: calibration
units: m
scene:
  bodies:
    - {name: ball, sphere: {center: [0, 0, 1], radius: 0.2}}
targets:
  - {name: T1, point: [0, 0, 0], normal: [0, 0, 1], acceptance_deg: 45}
instrument: {min_range: 0.1, max_range: 5}
observation_space:
  box: {min: [-1, -1, 2], max: [1, 1, 2.5]}
  spacing: 0.5
visibility: {plugin: embree-rays}
station_cover: {plugin: exact}
output: {dir: out}
