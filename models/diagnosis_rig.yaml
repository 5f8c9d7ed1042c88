# Diagnosis rig: the four-quadrant test rig of models/test_rig_4q.yaml (paper Fig. 1, one actuator) with every
# candidate effect of dcsim's diagnosis library OFF or at its nominal (ideal) value, so that `dcsim diagnose` can
# switch one on at a time and fit it:
#   servo pump: ideal displacement (no swash dynamics), no losses (options losses: coefficients / displacement:
#     first_order add them); cylinder: no friction, no leakage, constant bulk modulus; lines: straight hoses
#     without fittings (zeta = 0); check valves: linear characteristic, near-ideal cracking pressure 0.2 bar;
#     accumulator: isothermal gas (kappa = 1).
# Differences to test_rig_4q that make the effects observable (assumptions of the rig design, not of the paper):
#   - the low-pressure line is held by the accumulator alone during a record, not by the low-pressure relief valve:
#     the charge pump is throttled to 0.2 cm3/rev, which just makes up its own leakage (0.3 L/min), and the relief
#     valve is set at 35 bar, above every pressure the cycle reaches. Then the accumulator pressure tracks the oil
#     exchanged with the closed circuit (differential flow, pump case leakage) and its gas law (kappa).
#   - no shut-off valves (open, they only add a small orifice); no end stops (the cycle stays inside the stroke).
#   - start values at the equilibrium of the excitation's first load (30 kN + m g): pA0, the lines' p0 and the
#     controller's filtered force F0, so that a record starts quietly.
# Measured on the rig (see data/diagnosis/): rod position load.x, chamber pressures cyl.pA, cyl.pB, pump port
# pressures pump.A.p, pump.B.p, the low-pressure line acc.p, the swash angle pump.eps, the shaft torque shaft.M.
name: diagnosis_rig
description: Four-quadrant DC test rig with every diagnosis candidate effect off (nominal), for dcsim diagnose
fluid: {beta: 1.4e9 Pa, rho: 860 kg/m3, T: 40 degC}
components:
  shaft: {type: ShaftSpeed, n: 1500 rpm}
  pump: {type: ServoPump, V_max: 28 cm3/rev, eps_max: 0.95}
  cyl: {type: DifferentialCylinder, d_K: 80 mm, d_R: 56 mm, stroke: 500 mm, V_A0: 0.3 L, V_B0: 0.3 L, pA0: 89.6 bar,
        pB0: 20.4 bar}
  line_a: {type: Line, d: 16 mm, l: 2 m, zeta: 0, volume: lumped, p0: 89.6 bar}
  line_b: {type: Line, d: 16 mm, l: 2 m, zeta: 0, volume: lumped, p0: 20.4 bar}
  cv_a: {type: PilotCheckValve, p_open: 0.2 bar}   # feeds side A, piloted by side B
  cv_b: {type: PilotCheckValve, p_open: 0.2 bar}   # feeds side B, piloted by side A
  rv_a: {type: ReliefValve, p_set: 350 bar}
  rv_b: {type: ReliefValve, p_set: 350 bar}
  tank: {type: Tank}
  cp: {type: ChargePump, V: 0.2 cm3/rev, losses: constant, Q_S: 0.3 L/min, M_S: 0.8 N*m}   # delivers its own leakage
  rv_lp: {type: ReliefValve, p_set: 35 bar, G: 10 L/min/bar, width: 0.3 bar}
  acc: {type: Accumulator, V0: 2 L, p0: 12 bar, kappa: 1.0, p_init: 20 bar}
  load: {type: Mass, m: 1000 kg, x0: 100 mm}
  sensor: {type: PositionSensor}
  ctrl: {type: PositionController, K_v: 10 1/s, K_pf: 1e-5 m/(s*N), A_A: 50.27 cm2, A_B: 25.64 cm2,
         ff_area: load_side, V_max: 28 cm3/rev, n: 1500 rpm, F0: 39.8 kN}   # F0: the static load at the start
connections:
  - [shaft.flange, pump.shaft, cp.shaft]
  - [pump.A, line_a.A, cv_a.B, rv_a.A, cv_b.X]          # pump block, side A
  - [pump.B, line_b.A, cv_b.B, rv_b.A, cv_a.X]          # pump block, side B
  - [line_a.B, cyl.A]
  - [line_b.B, cyl.B]
  - [cp.P, acc.A, cv_a.A, cv_b.A, rv_a.B, rv_b.B, rv_lp.A]   # the low-pressure line
  - [tank.A, cp.S, rv_lp.B]
  - [cyl.rod, load.flange, sensor.flange]
  - [sensor.x, ctrl.x]
  - [cyl.F, ctrl.F]
  - [ctrl.eps_cmd, pump.eps_cmd]
run: {cycle: ../cycles/diagnosis_excitation.yaml, rtol: 1e-6, atol: 1e-6}
