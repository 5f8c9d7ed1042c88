# The paper's reference machine: a 160 kW demolition excavator with seven linear drives (differential cylinders),
# as a displacement-controlled (dc) and a load-sensing (ls) system on the same mechanics.
# The paper publishes no machine data; every value here is an assumption with its reason, from the public anchors
# in docs/references.md#excavator-class. Mechanics (geometry, masses, cylinder sizes): excavator_mechanics.yaml.
name: excavator
description: 160 kW demolition excavator, seven drives, DC (Fig. 1 per drive) and LS twin
builder: excavator
mechanics: excavator_mechanics.yaml
fluid:
  beta: {value: 1.2e9 Pa, range: [1.0e9 Pa, 1.4e9 Pa], source: "assumption: effective bulk modulus of mineral oil with hoses and a little entrained air, 1.0-1.4e9 Pa (references.md#fluid-anchors)"}
  rho: {value: 860 kg/m3, source: "datasheet: ISO VG46 mineral hydraulic oil, 860-870 kg/m3 at 15 degC"}
  T: {value: 50 degC, source: "assumption: usual operating oil temperature of a mobile machine's circuit, VG46 (ISO 3448) at 50 degC"}
engine: {n: {value: 1800 rpm, source: "assumption: rated speed of a 160 kW diesel of a 30-35 t excavator (1700-2000 rpm); all pumps on its gearbox"}}
cylinder:                      # defaults for every cylinder; bore, rod and stroke come from the mechanics file
  V_A0: {value: 2 L, range: [1.5 L, 2.5 L], source: "assumption: dead volume incl. the hose to the pump unit: ~4 m of 25 mm hose = 2 L"}
  V_B0: {value: 2 L, range: [1.5 L, 2.5 L], source: "assumption: as V_A0"}
  friction_from: {value: ../data/friction_cylinder_100kN.yaml, source: "assumption: Eq. 4/5 fitted to a synthetic stand-in for the paper's Fig. 4 measurement (data file says how it was made; the form is Simscape's Cylinder Friction block), scaled with the seal circumference (same seal type); no public measured friction of a 100-200 mm mobile cylinder found (docs/references.md)"}
  friction_ref_bore: 80 mm     # bore of that cylinder; friction scaled with the seal circumference
  end_stops: smooth            # a real cylinder has end stops: a rod that reaches one is held there (an open-loop LS drive that overshoots its stroke), not refused
  k_stop: {value: 1e9 N/m, source: "assumption: end cap, rod and pins in series, ~1e9 N/m for a 100-200 mm cylinder (steel, a stiffness k = E A / l of the rod alone is 0.5-1.7e9 N/m; references.md#cylinder-end-stops)"}
  zeta_stop: {value: 2, source: "assumption: a cushioned end (the cushion spear throttles the last 20-40 mm): near inelastic, damping ratio 2 against m_stop (references.md#cylinder-end-stops)"}
  w_stop: {value: 0.1 mm, source: "numerics: the width over which a stop's force sets in (smoothing; 0.1 mm, below the 1 mm a rod position is read to)"}
  m_stop: {value: 1000 kg, source: "assumption: the link mass reduced to a rod, order of magnitude of the excavator's reflected masses (0.3-5 t; references.md#cylinder-end-stops)"}
lines:                         # Eq. 9-10 for every hose between pump unit / valve block and a chamber (both systems)
  d: {value: 25 mm, source: "assumption: references.md#excavator-class, 3-8 m hoses of 20-32 mm bore on a boom"}
  l: {value: 5 m, range: [3 m, 8 m], source: "assumption: references.md#excavator-class, 3-8 m hoses on a boom"}
  zeta: {value: 4, range: [2, 6], source: "assumption: fittings, bends and the swivel joints of one hose run, 0.3-1 each over 4-8 elements"}
drives:                        # per drive: servo pump size (DC); standard closed-circuit sizes (references.md#excavator-class: 28-125 cm3/rev)
  # v_design: the drive's top speed (sizes the LS section); ls_section: meter-out edges sized for the overrunning
  # load the drive meets, ratio <= (A_A / A_B) sqrt(dp_comp / p_load) on the side the load pressurises
  boom_left:                              # peak 107 L/min on the piston side at 0.116 m/s: 71 cc at 1800 rpm = 128 L/min
    {V_max: {value: 71 cm3/rev, source: "datasheet: Rexroth A4VG size 71 (RA 92003, sizes 28-250), the smallest series size above the lift's 107 L/min peak at 1800 rpm"},
     v_design: {value: 0.15 m/s, source: "assumption: top boom cylinder speed of a 30-35 t excavator (0.1-0.2 m/s)"},
     ls_section: {ratio_AT: {value: 0.7, source: "rule: meter-out edge for the overrunning load, ratio <= (A_A/A_B) sqrt(dp_comp/p_load); lowering holds ~100 bar in A"},
                  ratio_BT: {value: 1.0, source: "rule: no overrunning load on B (class default)"}}}
  boom_right:
    {V_max: {value: 71 cm3/rev, source: "as boom_left (the pair shares the load)"}, v_design: {value: 0.15 m/s, source: "as boom_left"},
     ls_section: {ratio_AT: {value: 0.7, source: "as boom_left"}, ratio_BT: {value: 1.0, source: "as boom_left"}}}
  intermediate_left:                      # held in the lift: holding needs only the make-up of the unit's leakage
    {V_max: {value: 18 cm3/rev, source: "datasheet: Rexroth A10VG size 18 (RA 92750, sizes 18-63, 300 bar nominal), the smallest series closed-circuit pump; holding the ~110 bar load needs only its leakage make-up"},
     v_design: {value: 0.15 m/s, source: "assumption: as the boom (sizes the LS section only)"}}
  intermediate_right:
    {V_max: {value: 18 cm3/rev, source: "as intermediate_left"}, v_design: {value: 0.15 m/s, source: "as intermediate_left"}}
  stick:                                  # retracts under a pulling load: pump feeds B, 129 L/min at 0.24 m/s
    {V_max: {value: 90 cm3/rev, source: "datasheet: Rexroth A4VG size 90, the smallest series size above the lift's 129 L/min on B at 1800 rpm"},
     v_design: {value: 0.3 m/s, source: "assumption: top stick cylinder speed of the class (0.2-0.35 m/s)"},
     ls_section: {ratio_AT: {value: 1.5, source: "rule: A returns twice B's flow (area ratio)"},
                  ratio_BT: {value: 0.45, source: "rule: (A_A/A_B) sqrt(dp_comp/p_load); B holds the pulling load (~16 bar) when the stick first extends"}},
     hose: {d: {value: 32 mm, source: "assumption: the largest flows (253 L/min from A) run in the widest hose of references.md#excavator-class's 20-32 mm"},
            l: {value: 7 m, source: "assumption: along the boom to the stick cylinder"}}}
  tool:                                   # extends under a pulling load (motoring): 48 L/min through the pump
    {V_max: {value: 40 cm3/rev, source: "datasheet: Rexroth A4VG size 40, the smallest series size above the tool's 48 L/min at 1800 rpm (A10VG 28 gives 50 L/min with no margin)"},
     v_design: {value: 0.2 m/s, source: "assumption: top tool cylinder speed of the class"},
     ls_section: {ratio_AT: {value: 1.0, source: "rule: no overrunning load on A"},
                  ratio_BT: {value: 0.45, source: "rule: (A_A/A_B) sqrt(dp_comp/p_load); the load pressurises B (~20 bar)"}},
     hose: {d: {value: 20 mm, source: "assumption: the smallest bore of references.md#excavator-class's 20-32 mm, for 48 L/min"},
            l: {value: 9 m, source: "assumption: along boom, intermediate boom and stick to the tool cylinder"}}}
  clam:                                   # held closed
    {V_max: {value: 18 cm3/rev, source: "datasheet: Rexroth A10VG size 18, as the intermediate boom: holding needs only the leakage make-up"},
     v_design: {value: 0.1 m/s, source: "assumption: clam cylinder speed (sizes the LS section only)"}}
dc:
  pump:                                              # the sourced McCandlish-Dorey/Wilson law (pump_map: below), scaled to each size
    {displacement: first_order, f_bw: {value: 80 Hz, source: "paper: about 80 Hz bandwidth with a direct-drive valve"},
     losses: wilson}                                 # a user's Eq. 1 ISO 4409 fit instead: losses: map, loss_map: ../data/pump_map_10cc.yaml
  check_valve: {characteristic: fitted, data: {value: ../data/check_valve_NG10.yaml, source: "paper Fig. 6: NG10 pilot operated check valve, 1.5 bar cracking: the lowest catalogue opening pressure of Rexroth Z2S 10 (RE 21553: 1.5 / 3 / 6 / 10 bar, 120 L/min) and SV/SL 10 (RE 21468); the curve above cracking is a synthetic stand-in (poppet model, data file header): no catalogue dp at rated flow was read"}}
  relief: {p_set: {value: 350 bar, source: "datasheet: A4VG peak pressure (400 bar nominal, relief set below the cylinders' 350 bar rating)"}}
  unit: {port_volume: {value: 0.2 L, range: [0.1 L, 0.4 L], source: "assumption: oil in the servo pump housing's A and B passages and the valve block"}}
  low_pressure:                                      # one line for all drives (references.md#excavator-class: 20-25 bar, precharge 10-15 bar)
    charge_pump:                                     # pressure compensated, as the paper recommends with an accumulator
      {type: ChargePump, V: {value: 24.78 cm3/rev, source: "periodicity: the size that brings the low-pressure line back to its start over lift_7m (dcsim compare's periodic solve: 24.78 with the sourced pump law and the charge pump leakage Q_S of 1.46 L/min, 24.56 with 1 L/min; it stays the check; dcsim size)"},
       V_ref: {value: 16 cm3/rev, source: "the size Q_S and M_S belong to"}, losses: pressure_compensated,
       p_comp: {value: 24 bar, source: "references.md#excavator-class: low-pressure line 20-25 bar"}, dp_band: {value: 2 bar, source: "assumption: compensator proportional band of a small gear/vane unit"},
       Q_S: {value: 1.46 L/min, range: [1.04 L/min, 2.09 L/min], source: "assumption: the relative leakage of public trade data carried over: a gerotor pump (Hydreco 1919, 74 cm3/rev) delivers 93 % volumetrically at 34.5 bar and 1800 rpm (92 % at 1200 rpm; hydraulicstatic.com, docs/references.md, medium-low confidence); the same relative leakage at 16 cm3/rev and 1800 rpm, laminar (~ dp) down to p_ref 25 bar: 0.07 x 25/34.5 x 28.8 L/min = 1.46 L/min; range: 95-90 % at 34.5 bar (the trade statements for gerotor / gear pumps)"},
       M_S: {value: 2 N*m, range: [1.1 N*m, 4.3 N*m], source: "assumption: no public torque loss of a small gear / gerotor pump at 20-30 bar found; 2 N*m on the ideal 16 cc x 25 bar = 6.4 N*m is 76 % hydromechanical efficiency; range: 85-60 % (6.4 (1/eta - 1))"}}                     # 24.78 cc at 1800 rpm = 44.6 L/min: the lift's net differential flow + leakage
    relief: {type: ReliefValve, p_set: {value: 30 bar, source: "references.md#excavator-class: charge relief 20-30 bar"}}       # low-pressure relief valve, to tank
    acc:                                             # buffers the differential flows of the lift (about 7 L net)
      {type: Accumulator, V0: {value: 20 L, source: "assumption: initial design of dcsim size"}, p0: {value: 13 bar, source: "references.md#excavator-class: precharge 10-15 bar"},
       kappa: {value: 1.4, source: "adiabatic nitrogen (a 10 s cycle is faster than the gas's heat exchange)"}, p_init: {value: 23 bar, source: "assumption: start of the line (the periodic start replaces it)"}, state: pressure}   # adiabatic for a 10 s cycle; sizing needs acc.p as a state
  control: {K_v: {value: 5 1/s, source: "assumption: position loop gain well below the drives' hydraulic resonance (1-2 Hz arm modes)"}, zeta: 0.3}                   # position loop gain; damping ratio of the force feedback
ls:
  pump:                        # one LS variable pump for all drives (a 33 t machine carries 2 x 140-180 cc; one pump here)
    {V_max: {value: 260 cm3/rev, source: "references.md#excavator-class: a 33 t machine carries 2 x 140-180 cm3/rev; one pump of the summed peak flow, 260 cm3/rev (A4VG/A11VO top size class)"},
     dp_margin: {value: 20 bar, source: "paper: LS pressure difference 20 bar"},
     p_cut: {value: 350 bar, source: "datasheet: A11VO pressure cut-off, 350 bar nominal"},
     losses: wilson,                                 # the servo pumps' law (pump_map: below) at 260 cm3/rev: no LS pump loss data is public
     f_c: {value: 8 Hz, source: "assumption: LS pumps of this size answer a flow step in about 60-100 ms"}}
  section: {dp_comp: {value: 15 bar, source: "assumption: compensator setting 5 bar below the 20 bar margin (margin covers lines and the LS shuttles)"},
            u_design: {value: 0.8, source: "rule: a section reaches its drive's design speed at 80 % opening (a reserve for the operator)"},
            a_leak: {value: 1e-5, range: [1e-6, 1e-4], source: "assumption: spool clearance leakage as a fraction of the full area (5-15 um radial clearance)"}}
  relief: {p_set: {value: 350 bar, source: "datasheet: main relief at the cylinders' 350 bar rating"}}
sources:                       # parameters no value above sets: class defaults and values the builder derives
  "*_cyl.d_K": "mechanics: the cylinder's bore (excavator_mechanics.yaml)"
  "*_cyl.d_R": "mechanics: the cylinder's rod (excavator_mechanics.yaml)"
  "*_cyl.stroke": "mechanics: the cylinder's stroke (excavator_mechanics.yaml)"
  "*_spool.d_[KR]": "mechanics: the cylinder's bore and rod (excavator_mechanics.yaml)"
  "*_ctrl.A_[AB]": "derived: the cylinder's areas from bore and rod"
  "*_cyl.p[AB]0": "derived: the static pressures that hold the start pose (a start guess; the steady start solves for them)"
  "*.vol_*.p0": "derived: the static pressures that hold the start pose (a start guess)"
  "ls_pump.p0": "derived: the highest held load plus the margin (a start guess)"
  "*_ctrl.F0": "derived: the static cylinder force of the start pose (a quiet filter start)"
  "*_ctrl.K_pf": "derived: 2 zeta / sqrt(K_h m_eff), zeta 0.3 (assumption: damping of the drive's oil spring), machines/excavator.py"
  "*_ctrl.tau_pf": "derived: 16 / w_h, below the arm's coupled modes (eigenvalues of the linearised machine), machines/excavator.py"
  "*_ctrl.K_share": "derived: equalises a pair's forces within 0.2 s (assumption), machines/excavator.py"
  "*_ctrl.F_width": "numerical: switching width of the feedforward area (components/control/position.py)"
  "*_valve.A_max": "derived: meter-in area for the drive's v_design at u_design opening and dp_comp (machines/ls_builder.py)"
  "*_spool.A_max": "derived: as the valve section's A_max"
  "*.mu": "derived: the fluid's viscosity at fluid.T (VG46, ISO 3448, components/fluid.py)"
  "*.T": "fluid.T (the one fluid state)"
  "*.rho": "fluid.rho"
  "*_unit.cv_*.*": "paper Fig. 6 / class default of the pilot operated check valve (components/hydraulic/valves.py)"
  "*_ac_*.p_open": "assumption: make-up check valve of a mobile valve block, 0.3 bar cracking"
  "*_ac_*.*": "class default of the pilot operated check valve (components/hydraulic/valves.py)"
  "*.G": "class default: conductance of the open valve (components/hydraulic/valves.py)"
  "*width": "numerical: smoothing width of a switch (core/smooth.py), small against the physics it rounds"
  "*.pilot_width": "numerical: smoothing width of the pilot opening (core/smooth.py)"
  "*.dp_knee": "numerical: smoothing width at precharge (core/smooth.py)"
  "*.dp_lin": "numerical: laminar core of the orifice law (regularisation)"
  "*.dp_check": "numerical: smoothing width of the load-holding check"
  "*.gamma_rot": "numerical: sign smoothing of the torque loss at standstill"
  "*pump.drag_factor": "definition: 1, a loss map as fitted (losses: map only; the shipped pumps use losses: wilson)"
  "acc.V_dead": "assumption: oil in the accumulator's port and fitting (class default)"
  "*.p_atm": "standard atmosphere, 1.01325 bar (ISO 2533)"
  "*.p_vap": "assumption: vapour pressure of mineral oil, about 1 kPa absolute (class default, components/fluid.py)"
  "*.x_nuclei": "assumption: free gas of the cavitation nuclei at atmospheric pressure, 1e-7 (class default, components/fluid.py): sets only how the bulk modulus falls near vapour pressure"
  "*.n_air": "assumption: isothermal bubbles, n = 1 (class default, components/fluid.py)"
  "tank.p": "definition: gauge pressures, the tank at 0 bar"
  "soil.d_eps": "numerical: smooth onset of the cut depth at the ground line (1 cm, small against a 0.2-0.5 m cut)"
  "soil.v_eps": "numerical: speed over which the cutting force fades in (1 cm/s, small against 0.2-1 m/s tooth speeds)"
  "arm.payload_mass": "definition: extra payload on top of the mechanics file (none in the paper's lift)"
  "arm.d_joint": "assumption: joint bearing friction neglected (the cylinders' seal friction, Eq. 4, dominates)"
  "*_unit.pump.eps_max": "definition: full displacement at eps = 1"
  "boom_left_unit.charge_pump.m_*": "assumption: torque loss polynomial of a small gear/vane charge pump (class default, components/hydraulic/charge_pump.py)"
  "boom_left_unit.charge_pump.p_ref": "definition: the pressure the charge pump's losses belong to (class default)"
  "boom_left_unit.charge_pump.eps_min": "definition: the compensator may destroke fully"
  "boom_left_unit.charge_pump.omega_run": "numerical: speed below which the charge pump's losses fade out (class default)"
  "ls_pump.eps_m*": "definition: displacement limits 0 .. V_max"
  "ls_pump.f_bw": "assumption: swash-plate actuator of a large open-circuit LS pump, 15 Hz (class default)"
  "ls_pump.zeta": "assumption: damping ratio of the margin loop, 0.7 (class default)"
  "ls_pump.n_d": "numerical: derivative gain of the margin loop as a virtual capacitance (class default)"
  "ls_pump.V_P": "assumption: 1 L of oil in the pump outlet and the P line to the valve block"
  "ls_pump.G_bleed": "assumption: LS valve pilot flow and LS bleed, 0.12 L/min at 20 bar (class default)"
  "ls_pump.omega_floor": "numerical: shaft speed floor of the controller's flow gain (class default)"
  "*_valve.Cd": "textbook: discharge coefficient 0.6-0.7 of a sharp-edged spool orifice (Merritt)"
  "*_spool.Cd": "as the valve section's Cd"
  "*_valve.comp_ratio": "assumption: the compensator opens 4x the meter-in area (never the restriction)"
  "*_valve.dp_band": "assumption: compensator proportional band 1 bar (class default)"
  "*_valve.u_ls": "assumption: spool overlap before the LS port switches (class default)"
  "*_valve.ratio_[AB]T": "rule: no overrunning load on a held drive, class default 1"
  "*_spool.u_max": "definition: full opening"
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
pump_map:                      # the loss law of every servo pump and the LS pump (losses: wilson), one value for all eight
  # McCandlish-Dorey/Wilson form, losses/wilson.py; docs/studies/pump_losses.md. The coefficients are the one public fit of
  # a real axial piston unit; the last three values are its uncertainties (the band's factors).
  Cs: {value: 4.26e-9, source: "fit: Pourmovahed et al. 1992, 107 cm3/rev variable axial piston unit, laminar slip, as coded in github.com/jwills801/PTO-Comparison (Calc_Eff.m); secondary source, medium confidence"}
  Cv: {value: 2.35e4, source: "fit: Pourmovahed et al. 1992 (as Cs), viscous drag"}
  Cf: {value: 0.0537, source: "fit: Pourmovahed et al. 1992 (as Cs), Coulomb friction"}
  Ch: {value: 53.6, source: "fit: Pourmovahed et al. 1992 (as Cs), hydrodynamic torque (carries the stroke)"}
  Cst: {value: 0, source: "fit: Pourmovahed et al. 1992 (as Cs): no turbulent slip term"}
  beta_loss: {value: 1.7e9 Pa, source: "fit: Pourmovahed et al. 1992 (as Cs): bulk modulus of the compressibility term"}
  V_ref: {value: 107 cm3/rev, source: "fit: Pourmovahed et al. 1992: the fitted unit's displacement (the law scales from it)"}
  coulomb_at_zero: {value: 1, range: [0.2, 1], source: "assumption: the Coulomb torque Cf d dp holds at zero stroke, as the source codes it (1; the 1992 paper not read, so unverified); low end 0.2: most of it from the piston side forces, which vanish with the swash angle, leaving slipper and valve-plate friction (0.011 instead of 0.054 at zero stroke)"}
  k_V: {value: 1, range: [0.667, 1.333], source: "assumption: drag (viscous, hydrodynamic) scales linearly with displacement, as the source and published DC studies scale it (gap heights growing with the length scale); 4/3 if gaps stay constant (shear mu omega r^2 A / h), 2/3 if the drag were seal and bearing friction (~ circumference x radius)"}
  visc_factor: {value: 1, range: [0.53, 1.2], source: "assumption: the gaps run at the bulk oil's viscosity at fluid.T (VG46 at 50 degC, 30.0 cSt); range: the 16-36 cSt optimum operating viscosity of Rexroth's A4VG/A10VG datasheets (RA 92003, RA 92750), i.e. a warmer case (16 cSt) or a cooler oil (36 cSt)"}
soil:                          # soil at the bucket (components/mechanical/soil.py): fundamental earthmoving equation
  # Soil class: a medium cohesive soil (sandy clay / clay loam, "medium digging"), the class the dig cycles are written
  # for. McKyes (1985) and Reece (1964) give the equation, not one soil: every value below is an assumption inside the
  # textbook range of its class (docs/references.md, Working day). Above the ground line the soil exerts no force, so
  # cycles that never dig (lift_7m) are not changed by this section.
  tip: {body: shovel, point: {value: [0.95 m, -1.30 m], source: "assumption: tooth tip at the bottom front of the shell, below the clam hinge (0.85 m, 0.20 m) and ahead of the contents (0.45 m, -0.65 m); 9 cm above ground in the start pose"}}
  gamma: {value: 18 kN/m3, range: [16 kN/m3, 20 kN/m3], source: "assumption: bank unit weight of a moist clay loam, 16-20 kN/m3 (soil-mechanics textbook range for cohesive soils)"}
  c: {value: 15 kPa, range: [5 kPa, 30 kPa], source: "assumption: cohesion of a firm, not stiff, clay loam; 5 kPa (soft) .. 30 kPa (stiff)"}
  c_a: {value: 7 kPa, source: "assumption: soil-steel adhesion about half the cohesion (McKyes' tillage data put c_a below c)"}
  phi: {value: 30 deg, range: [25 deg, 35 deg], source: "assumption: internal friction angle of a clay loam, 25-35 deg"}
  delta: {value: 20 deg, source: "assumption: soil-steel friction about 2/3 phi (a usual rule for steel on soil)"}
  rake: {value: 45 deg, range: [35 deg, 60 deg], source: "assumption: effective rake of the bucket teeth against the cutting direction while filling"}
  q: {value: 0 Pa, source: "definition: no surcharge on the surface ahead of the cut"}
  width: {value: 1.5 m, source: "assumption: cutting width of a 1.8 m3 bucket of a 30-35 t machine (1.4-1.6 m)"}
  y_ground: {value: 0 m, source: "definition: the ground the crawler stands on (base frame y = 0); the dig cycles cut below it"}
  rho_loose: {value: 1470 kg/m3, source: "derived: the bank density 18 kN/m3 / g = 1835 kg/m3 over a swell factor of 1.25 (assumption for clay loam)"}
  V_heaped: {value: 1.8 m3, source: "assumption: heaped (ISO 7451) capacity of the 1300 kg shovel, inside the mechanics file's 1.5-2 m3"}
  tau_dump: {value: 0.3 s, source: "assumption: a cohesive load leaves the bucket within about a second of opening"}
  m0: {value: 0 kg, source: "definition: every cycle starts with an empty bucket"}
fuel:                          # Eq. 15
  eta_diesel: {value: 0.40, source: "paper: maximum diesel engine efficiency about 40 %"}
  eta_mech: {value: 0.98, source: "paper: gearbox and mechanical devices about 98 %"}
  H: {value: 42.5 MJ/kg, source: "paper: calorific value of diesel"}
  rho: {value: 835 kg/m3, source: "paper: density of diesel (EN 590: 820-845 kg/m3)"}
# algebraic_error_test (issue 14, measured on lift_7m against rtol 1e-8 with the test on): DC off: 559 instead of
# 1943 IDAS steps. LS keeps it on (off, IDAS fails its Newton iteration at the valve switches).
run: {cycle: ../cycles/lift_7m.yaml, rtol: 1e-5, atol: 1e-6, algebraic_error_test: {dc: false, ls: true}}
