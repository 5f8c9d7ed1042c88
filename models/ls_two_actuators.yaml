# Load-sensing (LS) test circuit: the paper's reference valve technology on two actuators with very different
# loads. One LS pump (margin 20 bar) feeds two proportional valve sections with upstream pressure compensators;
# the LS network passes the higher load pressure to the pump. Operated open loop: each spool opening comes from
# the desired velocity (VelocityToSpool). Ideal, lossless pump and cylinders, so that every loss in the ledger is
# throttling ('valves', plus 'relief' if the main relief opens, 'check_valves' when a make-up valve feeds a chamber).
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
  # make-up (anti-cavitation) check valves from tank into every chamber, as in every mobile valve block (the
  # excavator's LS builder has them too): a sinking load must not pull a chamber below tank pressure
  ac_hA: {type: PilotCheckValve, p_open: 0.3 bar}
  ac_hB: {type: PilotCheckValve, p_open: 0.3 bar}
  ac_lA: {type: PilotCheckValve, p_open: 0.3 bar}
  ac_lB: {type: PilotCheckValve, p_open: 0.3 bar}
connections:
  - [shaft.flange, pump.shaft]
  - [pump.P, relief.A, sec_h.P, sec_l.P]
  - [tank.A, pump.S, relief.B, sec_h.T, sec_l.T, ac_hA.A, ac_hA.X, ac_hB.A, ac_hB.X, ac_lA.A, ac_lA.X, ac_lB.A, ac_lB.X]
  - [sec_h.A, cyl_h.A, ac_hA.B]
  - [sec_h.B, cyl_h.B, ac_hB.B]
  - [sec_l.A, cyl_l.A, ac_lA.B]
  - [sec_l.B, cyl_l.B, ac_lB.B]
  - [cyl_h.rod, load_h.flange]
  - [cyl_l.rod, load_l.flange]
  - [ff_h.u, sec_h.u]
  - [ff_l.u, sec_l.u]
  - [sec_h.LS, lsn.in1]
  - [sec_l.LS, lsn.in2]
  - [lsn.out, pump.LS]
# default_inputs: the two masses are the whole loads; external forces a cycle may leave out are held at 0
run: {cycle: ../cycles/ls_two_lift.yaml, rtol: 1e-6, atol: 1e-6, default_inputs: [load_h.F_ext, load_l.F_ext]}
