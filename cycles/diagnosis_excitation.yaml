# Excitation for `dcsim diagnose` on models/diagnosis_rig.yaml (a vertical 1 t mass plus the process load
# load.F_ext, positive against extension). 13 s that visit every operating region the candidate effects of the
# diagnosis library need to be told apart (dcsim/studies/diagnosis/effects.py):
#   0.0 - 0.3 s   rest at 100 mm, 30 kN pushing (+ m g): the initial states are taken from this stretch
#   0.3 - 2.2 s   extend 140 mm under compression: pumping, high pressure (90 bar), high flow (35 L/min),
#                 accumulator discharging (the differential flow (A_A - A_B) v comes from the low-pressure line)
#   2.2 - 4.0 s   retract 140 mm, same load (aiding): motoring, accumulator charging
#   4.0 - 6.0 s   slow strokes of 8 mm and 2 mm with four reversals (8-16 mm/s): friction at low velocity,
#                 Stribeck peak against Coulomb level
#   6.0 - 8.3 s   the load turns from 30 kN pushing to 40 kN pulling while the rod creeps 20 mm; it dwells for a
#                 second (6.8 - 7.8 s) where the net force is 0 - 6 kN: there both chambers sit near the
#                 low-pressure level and one draws its oil through a check valve that is not piloted open (check
#                 valve cracking, entrained air at low pressure)
#   8.3 - 10.1 s  extend 120 mm under tension (aiding): motoring, accumulator discharging
#   10.1 - 11.9 s retract 120 mm under tension: pumping, high pressure (157 bar) in chamber B
#   11.9 - 13.0 s the pull drops by 15 kN within 0.05 s and returns at 12.4 s: the oil-spring resonance (about
#                 40 Hz, chamber A at the low pressure) and the displacement control respond (entrained air,
#                 swash-plate lag)
# Raised-cosine ramps everywhere (continuous velocity). Peak pump displacement 0.85 (no saturation).
name: diagnosis_excitation
description: Diagnosis excitation, 13 s - low velocity and reversals, high pressure, pumping and motoring, accumulator charging and discharging, load reversal, load step
duration: 13 s
dt: 10 ms
signals:
  ctrl.x_ref:
    type: sum
    terms:
      - {type: constant, value: 100 mm}
      - {type: ramp, from: 0 mm, to: 140 mm, start: 0.3 s, duration: 1.9 s}
      - {type: ramp, from: 0 mm, to: -140 mm, start: 2.2 s, duration: 1.8 s}
      - {type: ramp, from: 0 mm, to: 8 mm, start: 4.0 s, duration: 0.8 s}
      - {type: ramp, from: 0 mm, to: -8 mm, start: 4.8 s, duration: 0.8 s}
      - {type: ramp, from: 0 mm, to: 2 mm, start: 5.6 s, duration: 0.2 s}
      - {type: ramp, from: 0 mm, to: -2 mm, start: 5.8 s, duration: 0.2 s}
      - {type: ramp, from: 0 mm, to: 20 mm, start: 6.0 s, duration: 2.3 s}
      - {type: ramp, from: 0 mm, to: 120 mm, start: 8.3 s, duration: 1.8 s}
      - {type: ramp, from: 0 mm, to: -120 mm, start: 10.1 s, duration: 1.8 s}
  ctrl.v_ref: {derivative_of: ctrl.x_ref}
  load.F_ext:
    type: sum
    terms:
      - {type: ramp, from: 30 kN, to: -3 kN, start: 6.0 s, duration: 0.8 s}
      - {type: ramp, from: 0 kN, to: -7.5 kN, start: 6.8 s, duration: 1.0 s}    # net force 6 -> 0 kN, slowly
      - {type: ramp, from: 0 kN, to: -29.5 kN, start: 7.8 s, duration: 0.5 s}
      - {type: ramp, from: 0 kN, to: 15 kN, start: 11.9 s, duration: 0.05 s}
      - {type: ramp, from: 0 kN, to: -15 kN, start: 12.4 s, duration: 0.05 s}
