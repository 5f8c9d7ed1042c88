# Load-sensing (LS) test circuit: the paper's reference valve technology on two actuators with very different
# loads. One LS pump (margin 20 bar) feeds two proportional valve sections with upstream pressure compensators;
# the LS network passes the higher load pressure to the pump. Operated open loop: each spool opening comes from
# the desired velocity (VelocityToSpool). Ideal, lossless pump and cylinders, so that every loss in the ledger is
# throttling ('valves', plus 'relief' if the main relief opens).
# Sizes are assumptions of a small test rig, not from the paper: two 63/36 mm x 800 mm cylinders lifting 3000 kg
# (about 95 bar) and 800 kg (about 25 bar) vertically; a 45 cm3/rev pump at 1800 rpm (81 L/min).
# Lowering: the heavy section's A->T meter-out edge is half the meter-in area (ratio_AT 0.5), so the heavy load
# cannot overrun its meter-in (chamber B stays above 0 bar); the light section keeps ratio 1.
name: ls_two_actuators
description: LS pump, two pressure-compensated valve sections, two vertical loads of 3000 kg and 800 kg
fluid: {beta: 1.4e9 Pa, rho: 860 kg/m3, T: 40 degC}
components:
  shaft: {type: ShaftSpeed, n: 1800 rpm}
  pump: {type: LSPump, V_max: 45 cm3/rev, V_P: 1 L, dp_margin: 20 bar, p_cut: 230 bar, f_bw: 15 Hz, f_c: 5 Hz, n_d: 20}
  relief: {type: ReliefValve, p_set: 250 bar}       # main relief, P -> T
  tank: {type: Tank}
  lsn: {type: LSNetwork, n: 2, width: 0.5 bar}
  # heavy actuator
  sec_h: {type: LSValveSection, A_max: 25 mm2, dp_comp: 15 bar, ratio_AT: 0.5}
  ff_h: {type: VelocityToSpool, d_K: 63 mm, d_R: 36 mm, A_max: 25 mm2, dp_comp: 15 bar}
  cyl_h: {type: DifferentialCylinder, d_K: 63 mm, d_R: 36 mm, stroke: 800 mm, V_A0: 0.3 L, V_B0: 0.3 L,
          pA0: 95 bar, pB0: 2 bar}   # near the holding pressure: a guess for the steady start
  load_h: {type: Mass, m: 3000 kg, x0: 50 mm}
  # light actuator
  sec_l: {type: LSValveSection, A_max: 25 mm2, dp_comp: 15 bar, ratio_AT: 1.0}
  ff_l: {type: VelocityToSpool, d_K: 63 mm, d_R: 36 mm, A_max: 25 mm2, dp_comp: 15 bar}
  cyl_l: {type: DifferentialCylinder, d_K: 63 mm, d_R: 36 mm, stroke: 800 mm, V_A0: 0.3 L, V_B0: 0.3 L,
          pA0: 26 bar, pB0: 2 bar}   # near the holding pressure: a guess for the steady start
  load_l: {type: Mass, m: 800 kg, x0: 50 mm}
connections:
  - [shaft.flange, pump.shaft]
  - [pump.P, relief.A, sec_h.P, sec_l.P]
  - [tank.A, pump.S, relief.B, sec_h.T, sec_l.T]
  - [sec_h.A, cyl_h.A]
  - [sec_h.B, cyl_h.B]
  - [sec_l.A, cyl_l.A]
  - [sec_l.B, cyl_l.B]
  - [cyl_h.rod, load_h.flange]
  - [cyl_l.rod, load_l.flange]
  - [ff_h.u, sec_h.u]
  - [ff_l.u, sec_l.u]
  - [sec_h.LS, lsn.in1]
  - [sec_l.LS, lsn.in2]
  - [lsn.out, pump.LS]
run: {cycle: ../cycles/ls_two_lift.yaml, rtol: 1e-6, atol: 1e-6}
