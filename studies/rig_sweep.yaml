# A design-of-experiments on the DC test rig (models/test_rig_dc.yaml): how load mass and pump size move the
# losses and the peak pressure over the first 2 s of the sine cycle. `dcsim sweep studies/rig_sweep.yaml`
model: ../models/test_rig_dc.yaml
cycles: [../cycles/test_rig_sine.yaml]
t_end: 2 s                       # the lift from rest; drop it for the whole 10 s cycle
parameters:
  load.m: {values: [800 kg, 1150 kg, 1500 kg]}
  pump_size: {range: [24 cm3/rev, 36 cm3/rev], count: 3, set: [pump.V_max, ctrl.V_max]}  # pump and feedforward
method: grid                     # grid | lhs | random (with samples, seed)
metrics:
  - E_loss_J
  - E_in_J
  - E_out_J
  - V_S_ml                       # Eq. 15 with the paper's diesel constants
  - p_max_bar
  - p_lp_min_bar
  - closure_rel
  - p_A_mean_bar: mean(cyl.pA) / 1e5
  - efficiency: E_out_J / E_in_J
tolerances: {rtol: 1e-6, atol: 1e-6}
plot: {color: E_loss_J}
