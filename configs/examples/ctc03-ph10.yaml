# NIST CTC-03, a thin-walled sheet-metal bracket, with a PH10-like head: a 40 mm stylus with a
# Ø3 mm ball on a head of radius 5 mm, A 0-105°, B ±180° in 7.5° steps. The flanges and walls
# hide much of the part from a straight probe; the head reaches them by tilting the stylus while
# the ram stays out of the bracket. Face ids: `vantage faces data/nist_ctc03.stl`.
task: inspection
units: mm
scene:
  bodies:
    - {name: bracket, mesh: ../../data/nist_ctc03.stl, role: workpiece}
features:
  - {name: web-top, face: 7, samples: 5}        # the top of the bracket's web (z = 78)
  - {name: web-under, face: 8, samples: 5}      # its underside (z = 76)
  - {name: flange-in, face: 21, samples: 4}     # inner face of a flange (+y)
  - {name: flange-out, face: 2, samples: 4}     # outer face of the other flange (-y)
  - {name: end-wall, face: 14, samples: 4}      # the -x face of the end wall (x = 6.35)
  - {name: foot-top, face: 19, samples: 4}      # top of a mounting foot (z = 1.9)
  - {name: slope, face: 22, samples: 3}         # a 45° bend
probe:
  plugin: articulating-head
  params: {stylus_length: 40, ball_radius: 1.5, head_radius: 5, a_range: [0, 105], b_range: [-180, 180], step_deg: 7.5, threads: 2}
accessibility: {plugin: embree, params: {resolution: 32}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: exact}
candidates:    {resolution: 4}
output:        {dir: out/ctc03-ph10}
