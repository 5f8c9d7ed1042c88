# One displacement-controlled actuator of the paper's Fig. 1 (Rahmfeld & Ivantysynova) on a test rig, with ideal,
# lossless parts: the servo pump (1) between the two chambers of the differential cylinder (2), a constant
# low-pressure source feeding the lower-pressure chamber through two pilot operated check valves (3), two
# high-pressure relief valves. The cylinder lifts a vertical mass.
# Sizes are those of a small laboratory rig (assumptions, not from the paper): 28 cm3/rev at 1500 rpm gives
# 42 L/min; an 80/56 mm x 500 mm cylinder (alpha = 0.51) then moves at up to 0.14 m/s.
name: test_rig_dc
description: Single DC actuator (Fig. 1), ideal lossless components, vertical load mass
fluid: {beta: 1.4e9 Pa, rho: 860 kg/m3, T: 40 degC}
components:
  shaft: {type: ShaftSpeed, n: 1500 rpm}
  pump: {type: ServoPump, V_max: 28 cm3/rev}
  cyl: {type: DifferentialCylinder, d_K: 80 mm, d_R: 56 mm, stroke: 500 mm, V_A0: 0.5 L, V_B0: 0.5 L}
  lp: {type: PressureSource, p: 20 bar}          # constant low-pressure source (charge pump + accumulator later)
  cv_a: {type: PilotCheckValve}                  # feeds chamber A, piloted by chamber B
  cv_b: {type: PilotCheckValve}                  # feeds chamber B, piloted by chamber A
  rv_a: {type: ReliefValve, p_set: 350 bar}
  rv_b: {type: ReliefValve, p_set: 350 bar}
  load: {type: Mass, m: 1000 kg, x0: 150 mm}
  sensor: {type: PositionSensor}
  # K_pf = 2 zeta / sqrt(K_h m) with K_h ~ 3.6e7 N/m, m = 1000 kg, zeta ~ 0.3: active damping of the oil spring
  ctrl: {type: PositionController, K_v: 10 1/s, K_pf: 3e-6 m/(s*N), A_A: 50.27 cm2, V_max: 28 cm3/rev, n: 1500 rpm}
connections:
  - [shaft.flange, pump.shaft]
  - [pump.A, cyl.A, cv_a.B, rv_a.A, cv_b.X]
  - [pump.B, cyl.B, cv_b.B, rv_b.A, cv_a.X]
  - [lp.A, cv_a.A, cv_b.A, rv_a.B, rv_b.B]
  - [cyl.rod, load.flange, sensor.flange]
  - [sensor.x, ctrl.x]
  - [cyl.F, ctrl.F]
  - [ctrl.eps_cmd, pump.eps_cmd]
# default_inputs: the vertical mass is the whole load; the external force a cycle may leave out is held at 0
run: {cycle: ../cycles/test_rig_sine.yaml, rtol: 1e-6, atol: 1e-6, default_inputs: [load.F_ext]}
