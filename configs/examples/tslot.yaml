# A T-slot block: a 12 mm wide, 10 mm high slot under two lips that leave a 4 mm gap, closed at
# -y and open at +y below z = 10. Its floor is *accessible* from above (a line fits through the
# gap) but a Ø6 mm ball cannot get through: accessible, not approachable (the 1998 paper's
# Figure 4). Without approach verification the plan uses one setup; tslot-approach.yaml adds the
# `approach` key, verification rejects the top for the floor, and the plan backtracks to +y.
task: inspection
units: mm
scene:
  bodies:
    - {name: base, box: {min: [-40, -50, -20], max: [40, 50, 0]}, role: workpiece}
    - {name: wall-left, box: {min: [-40, -50, 0], max: [-6, 50, 10]}, role: workpiece}
    - {name: wall-right, box: {min: [6, -50, 0], max: [40, 50, 10]}, role: workpiece}
    - {name: lip-left, box: {min: [-40, -50, 10], max: [-2, 50, 14]}, role: workpiece}
    - {name: lip-right, box: {min: [2, -50, 10], max: [40, 50, 14]}, role: workpiece}
    - {name: end-closed, box: {min: [-40, -52, 0], max: [40, -50, 14]}, role: workpiece}
    - {name: end-open, box: {min: [-40, 50, 10], max: [40, 52, 14]}, role: workpiece}
    - {name: clamp, box: {min: [-40, 30, 14], max: [-10, 34, 40]}, role: fixture}   # hides the lip from +y
    # A keep-out volume: the clearance the clamp's screw and the operator's hand need. The probe
    # may not enter it (checked as a solid), lines of sight in a calibration job pass through it.
    - {name: clamp-clearance, box: {min: [-42, 28, 40], max: [-8, 36, 60]}, role: keep_out}
features:
  - {name: slot-floor, points: [[0, 0, 0]], normals: [[0, 0, 1]]}
  - {name: lip-top, points: [[-20, 0, 14]], normals: [[0, 0, 1]]}
setups:        {from: any}                                # any direction: the slot's open end is not a resting pose
probe:         {plugin: straight, params: {offset: 3}}
accessibility: {plugin: embree, params: {resolution: 32}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: exact}
output:        {dir: out/tslot}
