task: inspection
units: mm
scene:
  bodies:
    - {name: block, box: {min: [0, 0, 0], max: [20, 10, 5]}}
    - {name: pin, cylinder: {from: [5, 5, 5], to: [5, 5, 15], radius: 1, segments: 8}, role: fixture}
features:
  - {name: top, points: [[10, 5, 5]], normals: [[0, 0, 1]]}
  - {name: side, face: 1, body: block, samples: 2}
probe: {plugin: straight, params: {offset: 1, near: 0.5, far: 30}}
accessibility: {plugin: raster, params: {resolution: 8, policy: pessimistic}}
cone: {plugin: cubemap}
setup_cover: {plugin: greedy}
candidates: {resolution: 2}
output: {dir: out, images: false}
