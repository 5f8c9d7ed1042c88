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
drives:                        # per drive: servo pump size (DC); standard closed-circuit sizes (REFERENCE: 28-125 cm3/rev)
  boom_left: {V_max: 71 cm3/rev}          # peak 107 L/min on the piston side at 0.116 m/s: 71 cc at 1800 rpm = 128 L/min
  boom_right: {V_max: 71 cm3/rev}
  intermediate_left: {V_max: 28 cm3/rev}  # held in the lift: the smallest size that holds and corrects drift
  intermediate_right: {V_max: 28 cm3/rev}
  stick: {V_max: 90 cm3/rev}              # retracts under a pulling load: pump feeds B, 129 L/min at 0.24 m/s
  tool: {V_max: 40 cm3/rev}               # extends under a pulling load (motoring): 48 L/min through the pump
  clam: {V_max: 28 cm3/rev}               # held closed
dc:
  pump:                                              # Eq. 1-2: the measured 10.5 cm3/rev map, scaled to each size
    {displacement: first_order, f_bw: 80 Hz, losses: map, loss_map: ../data/pump_map_10cc.yaml}  # paper: ~80 Hz
  check_valve: {characteristic: fitted, data: ../data/check_valve_NG10.yaml}    # Fig. 6, NG10, 1.5 bar
  relief: {p_set: 350 bar}
  low_pressure:
    source: {type: PressureSource, p: 20 bar}        # REFERENCE: charge / low pressure about 20-25 bar
  control: {K_v: 5 1/s, zeta: 0.3}                   # position loop gain; damping ratio of the force feedback
fuel: {eta_diesel: 0.40, eta_mech: 0.98, H: 42.5 MJ/kg, rho: 835 kg/m3}   # paper, Eq. 15
run: {cycle: ../cycles/lift_7m.yaml, rtol: 1e-5, atol: 1e-6}
