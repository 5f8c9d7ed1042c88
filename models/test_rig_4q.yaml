# The full circuit of the paper's Fig. 1 (Rahmfeld & Ivantysynova) with one actuator on a four-quadrant test rig,
# every loss model on:
#   (1) servo pump, 28 cm3/rev at 1500 rpm, first-order displacement control at 80 Hz (the paper's bandwidth),
#       loss map of the 10.5 cm3/rev pump (data/pump_map_10cc.yaml, SYNTHETIC, Eq. 1-2) scaled to 28 cm3/rev
#   (2) differential cylinder 80/56 mm x 500 mm (alpha = 0.51) with Stribeck friction (Eq. 4-5, the fit of
#       data/friction_cylinder_100kN.yaml, SYNTHETIC, same cylinder size), seal-gap leakage (Eq. 6-7), end stops
#   lines between the pump block and the cylinder (Eq. 9-10): 16 mm hoses, 2 m, two bends and two fittings each
#   (3) two pilot operated check valves NG10 (data/check_valve_NG10.yaml, SYNTHETIC, Fig. 6 / Eq. 11)
#   (4) charge pump 4 cm3/rev on the same shaft, constant losses (Eq. 12), from the tank into the low-pressure line
#   (5) accumulator 2 L, 12 bar precharge, adiabatic gas, on the low-pressure line
#   (6) two shut-off valves at the cylinder ports, open (they hold the load on pump failure)
#   two high-pressure relief valves (350 bar, into the low-pressure line), one low-pressure relief valve (25 bar,
#   to the tank); a vertical 1 t mass with gravity plus the process load input load.F_ext; position control.
# Sizes are those of a small laboratory rig (assumptions, not from the paper). The cycle cycles/four_quadrant.yaml
# runs all four quadrants. The ideal, lossless twin of this circuit is models/test_rig_dc.yaml.
name: test_rig_4q
description: Single DC actuator, full Fig. 1 circuit with charge pump, accumulator, lines, shut-off valves; all losses
fluid: {beta: 1.4e9 Pa, rho: 860 kg/m3, T: 40 degC}
components:
  shaft: {type: ShaftSpeed, n: 1500 rpm}
  pump: {type: ServoPump, V_max: 28 cm3/rev, displacement: first_order, f_bw: 80 Hz, eps_max: 0.95,
         losses: map, loss_map: ../data/pump_map_10cc.yaml}
  cyl: {type: DifferentialCylinder, d_K: 80 mm, d_R: 56 mm, stroke: 500 mm, V_A0: 0.3 L, V_B0: 0.3 L, pA0: 90 bar, pB0: 25 bar,
        friction: stribeck, f_v: 2023 N*s/m, F_C: 496 N, F_H: 706 N, c_H: 39.3 s/m, gamma: 1000 s/m,
        leakage: gap, l_G: 20 mm,
        end_stops: smooth, stop_damping: coefficient, k_stop: 1e9 N/m, d_stop: 1e6 N*s/m, w_stop: 0.1 mm}
  # pump block -> cylinder: hose 16 mm x 2 m, zeta = 2 bends (0.3 each) + 2 fittings (0.5 each); own oil volume
  line_a: {type: Line, d: 16 mm, l: 2 m, zeta: 1.6, volume: lumped, p0: 90 bar}
  line_b: {type: Line, d: 16 mm, l: 2 m, zeta: 1.6, volume: lumped, p0: 25 bar}
  sov_a: {type: ShutOffValve, A_max: 1.5 cm2, open: 1}
  sov_b: {type: ShutOffValve, A_max: 1.5 cm2, open: 1}
  cv_a: {type: PilotCheckValve, characteristic: fitted, data: ../data/check_valve_NG10.yaml}  # feeds side A
  cv_b: {type: PilotCheckValve, characteristic: fitted, data: ../data/check_valve_NG10.yaml}  # feeds side B
  rv_a: {type: ReliefValve, p_set: 350 bar}
  rv_b: {type: ReliefValve, p_set: 350 bar}
  tank: {type: Tank}
  cp: {type: ChargePump, V: 4 cm3/rev, V_ref: 4 cm3/rev, losses: constant, Q_S: 0.3 L/min, M_S: 0.8 N*m}
  rv_lp: {type: ReliefValve, p_set: 25 bar, G: 10 L/min/bar, width: 0.3 bar}   # 6 L/min: 0.6 bar override
  acc: {type: Accumulator, V0: 2 L, p0: 12 bar, kappa: 1.4, p_init: 25.5 bar, state: pressure}  # sizing needs acc.p as a state
  load: {type: Mass, m: 1000 kg, x0: 100 mm}
  sensor: {type: PositionSensor}
  # K_pf = 2 zeta / sqrt(K_h m), K_h ~ beta A_A^2 / V_A ~ 3e7 N/m (the low side sits on the accumulator), zeta ~ 0.3;
  # the feedforward area follows the loaded chamber (A_A under compression, A_B under tension)
  ctrl: {type: PositionController, K_v: 10 1/s, K_pf: 1e-5 m/(s*N), A_A: 50.27 cm2, A_B: 25.64 cm2,
         ff_area: load_side, V_max: 28 cm3/rev, n: 1500 rpm}
connections:
  - [shaft.flange, pump.shaft, cp.shaft]
  - [pump.A, line_a.A, cv_a.B, rv_a.A, cv_b.X]          # pump block, side A
  - [pump.B, line_b.A, cv_b.B, rv_b.A, cv_a.X]          # pump block, side B
  - [line_a.B, sov_a.A]
  - [line_b.B, sov_b.A]
  - [sov_a.B, cyl.A]
  - [sov_b.B, cyl.B]
  - [cp.P, acc.A, cv_a.A, cv_b.A, rv_a.B, rv_b.B, rv_lp.A]   # the low-pressure line
  - [tank.A, cp.S, rv_lp.B]
  - [cyl.rod, load.flange, sensor.flange]
  - [sensor.x, ctrl.x]
  - [cyl.F, ctrl.F]
  - [ctrl.eps_cmd, pump.eps_cmd]
design:                       # low-pressure source sizing (the paper: optimise it for the working cycle)
  acc.V0: [0.5 L, 10 L]
  acc.p0: [5 bar, 25 bar]
  cp.V: [0.5 cm3/rev, 10 cm3/rev]
sizing:                       # dcsim size: what the design variables above must achieve
  method: staged               # friction and end stops make the whole-DAE collocation hard: size the torn-out source
  line_pressure: acc.p         # the low-pressure line's pressure (state of the accumulator)
  accumulator: acc
  losses: [cp, rv_lp]          # the objective: energy lost in the charge pump and the low-pressure relief
  p_min: 15 bar                # above the pump inlet's and the check valves' cavitation limit, with margin
  p_max: 24.5 bar              # below the low-pressure relief's 25 bar setting
  weights: [0, 100, 1000]      # J per litre of accumulator: the Pareto front's trade-off
  mesh_dt: 20 ms
run: {cycle: ../cycles/four_quadrant.yaml, rtol: 1e-6, atol: 1e-6}
