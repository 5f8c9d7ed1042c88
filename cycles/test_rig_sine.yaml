# Test rig cycle: the cylinder swings 200 mm up and down around mid-stroke, starting at rest at the bottom.
name: test_rig_sine
description: Sinusoidal position reference, 0.15 Hz, 100 mm amplitude, starting at rest
duration: 10 s
dt: 5 ms
signals:
  ctrl.x_ref: {type: sine, offset: 250 mm, amplitude: 100 mm, frequency: 0.15 Hz, phase: -90 deg}
  ctrl.v_ref: {derivative_of: ctrl.x_ref}
