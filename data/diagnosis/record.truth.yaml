# TRUTH of a synthetic record: the hidden effect and its values. dcsim diagnose never reads this file.
effect: stribeck_friction
magnitude: 1.0
values:
  cyl.F_H: 800.0
  cyl.F_C: 300.0
display:
  cyl.F_H: 800 N
  cyl.F_C: 300 N
deviations: {}
noise_scale: 1.0
seed: 1
model: ../../models/diagnosis_rig.yaml
cycle: ../../cycles/diagnosis_excitation.yaml
