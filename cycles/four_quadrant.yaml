# Four-quadrant cycle for models/test_rig_4q.yaml (vertical 1 t mass plus the process load load.F_ext).
#   0.5 - 3.0 s   extend 200 mm, compressive load (30 kN + m g):   pumping,  extending    (quadrant I)
#   3.5 - 6.0 s   retract 200 mm, same load (it aids the motion):   motoring, retracting   (quadrant II)
#   6.2 - 8.0 s   hold, the load turns from 30 kN pushing to 40 kN pulling (net tension 30 kN)
#   8.5 - 11.0 s  extend 200 mm, tensile load (it aids the motion): motoring, extending    (quadrant IV)
#   11.5 - 14.0 s retract 200 mm, tensile load:                     pumping,  retracting   (quadrant III)
# Raised-cosine ramps everywhere (continuous velocity; peak 0.126 m/s, 38 L/min through the pump under compression).
name: four_quadrant
description: Extend and retract under a resistive and under an aiding load, in both load directions
duration: 14.5 s
dt: 5 ms
signals:
  ctrl.x_ref:
    type: sum
    terms:
      - {type: constant, value: 100 mm}
      - {type: ramp, from: 0 mm, to: 200 mm, start: 0.5 s, duration: 2.5 s}
      - {type: ramp, from: 0 mm, to: -200 mm, start: 3.5 s, duration: 2.5 s}
      - {type: ramp, from: 0 mm, to: 200 mm, start: 8.5 s, duration: 2.5 s}
      - {type: ramp, from: 0 mm, to: -200 mm, start: 11.5 s, duration: 2.5 s}
  ctrl.v_ref: {derivative_of: ctrl.x_ref}
  load.F_ext: {type: ramp, from: 30 kN, to: -40 kN, start: 6.2 s, duration: 1.8 s}  # positive: pushes against +x
