# The paper's reference machine: a 160 kW demolition excavator with seven linear drives (differential cylinders),
# as a displacement-controlled (dc) and a load-sensing (ls) system on the same mechanics.
# The paper publishes no machine data; every value here is an assumption with its reason, from the public anchors
# in shared/REFERENCE.md. Mechanics (geometry, masses, cylinder sizes): excavator_mechanics.yaml.
name: excavator
description: 160 kW demolition excavator, seven drives, DC (Fig. 1 per drive) and LS twin
builder: excavator
mechanics: excavator_mechanics.yaml
fluid: {beta: 1.2e9 Pa, rho: 860 kg/m3, T: 50 degC}   # effective bulk modulus with hoses (1.0-1.4e9 Pa), VG46 at 50 degC
engine: {n: 1800 rpm}          # rated speed of a 160 kW diesel of this class (assumption); all pumps on its gearbox
cylinder:                      # defaults for every cylinder; bore, rod and stroke come from the mechanics file
  V_A0: 2 L                    # dead volume incl. the hose to the pump unit: ~4 m of 25 mm hose = 2 L
  V_B0: 2 L
  friction_from: ../data/friction_cylinder_100kN.yaml   # Eq. 4/5 fitted to the (synthetic) Fig. 4 measurement
  friction_ref_bore: 80 mm     # bore of that cylinder; friction scaled with the seal circumference
lines:                         # Eq. 9-10 for every hose between pump unit / valve block and a chamber (both systems)
  d: 25 mm                     # REFERENCE: 3-8 m hoses of 20-32 mm bore on a boom
  l: 5 m
  zeta: 4                      # fittings, bends and the swivel joints of one hose run (assumption)
drives:                        # per drive: servo pump size (DC); standard closed-circuit sizes (REFERENCE: 28-125 cm3/rev)
  # v_design: the drive's top speed (sizes the LS section); ls_section: meter-out edges sized for the overrunning
  # load the drive meets, ratio <= (A_A / A_B) sqrt(dp_comp / p_load) on the side the load pressurises
  boom_left:                              # peak 107 L/min on the piston side at 0.116 m/s: 71 cc at 1800 rpm = 128 L/min
    {V_max: 71 cm3/rev, v_design: 0.15 m/s, ls_section: {ratio_AT: 0.7, ratio_BT: 1.0}}   # lowering holds ~100 bar in A
  boom_right: {V_max: 71 cm3/rev, v_design: 0.15 m/s, ls_section: {ratio_AT: 0.7, ratio_BT: 1.0}}
  intermediate_left: {V_max: 28 cm3/rev, v_design: 0.15 m/s}   # held in the lift: the smallest size that holds it
  intermediate_right: {V_max: 28 cm3/rev, v_design: 0.15 m/s}
  stick:                                  # retracts under a pulling load: pump feeds B, 129 L/min at 0.24 m/s
    {V_max: 90 cm3/rev, v_design: 0.3 m/s, ls_section: {ratio_AT: 1.5, ratio_BT: 0.45},   # A returns twice B's flow;
     hose: {d: 32 mm, l: 7 m}}           # the largest flows (253 L/min from A) run in the widest hose, along the boom
                                          # B holds the pulling load (~16 bar) when the stick first extends
  tool:                                   # extends under a pulling load (motoring): 48 L/min through the pump
    {V_max: 40 cm3/rev, v_design: 0.2 m/s, ls_section: {ratio_AT: 1.0, ratio_BT: 0.45},   # the load pressurises B (~20 bar)
     hose: {d: 20 mm, l: 9 m}}           # along boom, intermediate boom and stick to the tool cylinder
  clam: {V_max: 28 cm3/rev, v_design: 0.1 m/s}                  # held closed
dc:
  pump:                                              # Eq. 1-2: the measured 10.5 cm3/rev map, scaled to each size
    {displacement: first_order, f_bw: 80 Hz, losses: map, loss_map: ../data/pump_map_10cc.yaml}  # paper: ~80 Hz
  check_valve: {characteristic: fitted, data: ../data/check_valve_NG10.yaml}    # Fig. 6, NG10, 1.5 bar
  relief: {p_set: 350 bar}
  unit: {port_volume: 0.2 L}                         # oil in the servo pump housing's A and B passages
  low_pressure:                                      # one line for all drives (REFERENCE: 20-25 bar, precharge 10-15 bar)
    charge_pump:                                     # pressure compensated, as the paper recommends with an accumulator
      {type: ChargePump, V: 16 cm3/rev, V_ref: 16 cm3/rev, losses: pressure_compensated, p_comp: 24 bar, dp_band: 2 bar,
       Q_S: 1 L/min, M_S: 2 N*m}                     # 16 cc at 1800 rpm = 29 L/min: mean differential flow + leakage
    relief: {type: ReliefValve, p_set: 30 bar}       # low-pressure relief valve, to tank
    acc:                                             # buffers the differential flows of the lift (about 7 L net)
      {type: Accumulator, V0: 20 L, p0: 13 bar, kappa: 1.4, p_init: 23 bar}   # adiabatic for a 10 s cycle
  control: {K_v: 5 1/s, zeta: 0.3}                   # position loop gain; damping ratio of the force feedback
ls:
  pump:                        # one LS variable pump for all drives (a 33 t machine carries 2 x 140-180 cc; one pump here)
    {V_max: 260 cm3/rev, dp_margin: 20 bar, p_cut: 350 bar, losses: map, loss_map: ../data/pump_map_10cc.yaml,
     f_c: 8 Hz}                 # margin loop: LS pumps of this size answer a flow step in about 60-100 ms
  section: {dp_comp: 15 bar, u_design: 0.8, a_leak: 1e-5}   # compensator setting below the 20 bar margin
  relief: {p_set: 350 bar}
design:                        # dcsim size: the DC machine's low-pressure source (bounds for the optimisation)
  acc.V0: [5 L, 60 L]
  acc.p0: [5 bar, 20 bar]
  boom_left_unit.charge_pump.V: [5 cm3/rev, 40 cm3/rev]
  boom_left_unit.charge_pump.p_comp: [18 bar, 28 bar]   # compensator setting: where the charge pump backs off
sizing:
  method: staged               # the source torn out and sized on the drives' recorded flows, checked on the machine
  line_pressure: acc.p
  accumulator: acc
  losses: [boom_left_unit.charge_pump, boom_left_unit.relief]   # charge pump and low-pressure relief
  p_min: 16 bar                # check valves (1.5 bar) and pump inlets keep well above cavitation
  p_max: 29 bar                # below the 30 bar low-pressure relief
  weights: [0, 20, 50, 200]    # J per litre of accumulator volume: the Pareto front
  mesh_dt: 100 ms              # five recording steps: the mesh check reports what this resolves
fuel: {eta_diesel: 0.40, eta_mech: 0.98, H: 42.5 MJ/kg, rho: 835 kg/m3}   # paper, Eq. 15
run: {cycle: ../cycles/lift_7m.yaml, rtol: 1e-5, atol: 1e-6}
