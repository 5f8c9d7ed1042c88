# A single displacement-controlled actuator whose low-pressure line is a real low-pressure source: a fixed charge
# pump on the shaft, a gas accumulator and a low-pressure relief valve (Fig. 1 items 4 and 5). The parts of the
# circuit that do not take part in the sizing (friction, lines, end stops) are left ideal so that the
# optimal-control problem stays small and smooth; dcsim size finds the accumulator and charge pump that keep
# the line within its pressure band at the least loss.
name: sizing_rig
description: One DC actuator with charge pump, accumulator and low-pressure relief (sizing of the LP source)
fluid: {beta: 1.4e9 Pa, rho: 860 kg/m3, T: 40 degC}
components:
  shaft: {type: ShaftSpeed, n: 1500 rpm}
  tank: {type: Tank}
  pump: {type: ServoPump, V_max: 28 cm3/rev, losses: coefficients, G_S: 0.05 L/min/bar, C_f: 0.02, M_0: 1 N*m}
  cyl: {type: DifferentialCylinder, d_K: 80 mm, d_R: 56 mm, stroke: 500 mm, V_A0: 0.5 L, V_B0: 0.5 L}
  cv_a: {type: PilotCheckValve}
  cv_b: {type: PilotCheckValve}
  rv_a: {type: ReliefValve, p_set: 350 bar}
  rv_b: {type: ReliefValve, p_set: 350 bar}
  cp: {type: ChargePump, V: 4 cm3/rev, V_ref: 4 cm3/rev, losses: constant, Q_S: 0.3 L/min, M_S: 0.8 N*m}   # 6 L/min at 1500 rpm; losses of this size
  rv_lp: {type: ReliefValve, p_set: 25 bar, G: 10 L/min/bar, width: 0.3 bar}
  acc: {type: Accumulator, V0: 2 L, p0: 12 bar, kappa: 1.4, p_init: 22 bar, state: pressure}   # sizing needs acc.p as a state
  load: {type: Mass, m: 1000 kg, x0: 150 mm}
  sensor: {type: PositionSensor}
  ctrl: {type: PositionController, K_v: 10 1/s, K_pf: 3e-6 m/(s*N), A_A: 50.27 cm2, V_max: 28 cm3/rev, n: 1500 rpm}
connections:
  - [shaft.flange, pump.shaft, cp.shaft]
  - [pump.A, cyl.A, cv_a.B, rv_a.A, cv_b.X]
  - [pump.B, cyl.B, cv_b.B, rv_b.A, cv_a.X]
  - [cp.P, acc.A, cv_a.A, cv_b.A, rv_a.B, rv_b.B, rv_lp.A]   # the low-pressure line
  - [tank.A, cp.S, rv_lp.B]
  - [cyl.rod, load.flange, sensor.flange]
  - [sensor.x, ctrl.x]
  - [cyl.F, ctrl.F]
  - [ctrl.eps_cmd, pump.eps_cmd]
design:
  acc.V0: [0.2 L, 10 L]
  acc.p0: [5 bar, 20 bar]
  cp.V: [0.5 cm3/rev, 10 cm3/rev]
sizing:
  line_pressure: acc.p
  accumulator: acc
  losses: [cp, rv_lp]
  p_min: 15 bar
  p_max: 24.5 bar
  weights: [0, 100, 1000]
  mesh_dt: 50 ms
# default_inputs: the vertical mass is the whole load; the external force a cycle may leave out is held at 0
run: {cycle: ../cycles/test_rig_sine.yaml, rtol: 1e-6, atol: 1e-6, default_inputs: [load.F_ext]}
