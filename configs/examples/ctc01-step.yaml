# NIST CTC-01 read from its STEP file (mesh-occt, chosen by the extension): features are CAD
# faces, by their B-rep face number (`vantage faces data/nist_ctc01.stp` lists them, with their
# surface type, exact area and STEP entity) or by a point on the face. The report's face table
# carries what the file says of each face. Otherwise as ctc01-straight.yaml.
task: inspection
units: mm
scene:
  bodies:
    - {name: part, mesh: ../../data/nist_ctc01.stp, role: workpiece}
loader: {plugin: mesh-occt, params: {linear_deflection: 0.01, relative: true, angular_deflection_deg: 20}}
features:
  - {name: top, face: 3, samples: 5}              # the plate's top face (z = 0), ADVANCED_FACE #300
  - {name: bottom, face: 68, samples: 5}          # the underside of the plate (z = -50)
  - {name: side, face: 48, samples: 3}            # the -X end face
  - {name: lug-hole, face_at: [-335.5, -175, -50], samples: 4}   # a point on the bore of a corner lug (face 77)
probe:         {plugin: straight, params: {near: 0, far: .inf, radius: 0}}
accessibility: {plugin: raster, params: {resolution: 32, policy: center}}
cone:          {plugin: cubemap}
setup_cover:   {plugin: exact}
output:        {dir: out}
