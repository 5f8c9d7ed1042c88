# Which columns of record.csv are replayed as model inputs and which are measurements to compare,
# with each sensor's noise (standard deviation). Read by dcsim diagnose.
model: ../../models/diagnosis_rig.yaml
inputs: [load.F_ext, ctrl.x_ref, ctrl.v_ref]
measurements:
  load.x: {noise: 0.02 mm}
  cyl.pA: {noise: 0.2 bar}
  cyl.pB: {noise: 0.2 bar}
  pump.A.p: {noise: 0.2 bar}
  pump.B.p: {noise: 0.2 bar}
  acc.p: {noise: 0.05 bar}
  pump.eps: {noise: 0.002}
  shaft.M: {noise: 0.2 N*m}
