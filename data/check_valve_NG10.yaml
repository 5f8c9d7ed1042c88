# Fitted by dcsim.losses.fitting from data/check_valve_NG10.csv
# pilot operated check valve dp(Q) fitted to data/check_valve_NG10.csv: 60 points, 8 parameters
#   dp_normal: R2 = 0.99849, RMS = 0.03036 bar, worst error 0.08751 bar (measured 2.761 bar) at Q = 36 L/min, T = 40 degC
#   dp_reverse: R2 = 0.99951, RMS = 0.02404 bar, worst error -0.07495 bar (measured 2.415 bar) at Q = 48 L/min, T = 40 degC
#   note: opening pressure fixed at 1.5 bar
model: pilot operated check valve, dp(Q) polynomials per direction (paper Fig. 6), dcsim.losses.check_valve
oil: {name: HLP32, nu_40: 32 cSt, nu_100: 5.4 cSt}   # the (synthetic) measurement's oil, CSV header
source: fitted to data/check_valve_NG10.csv
open_width: 0.05 bar
reg_width: 0.001 bar
temperatures: [40 degC, 60 degC]
p_open: [1.5 bar, 1.5 bar]
a1: [0.025928052 bar/(L/min), 0.022634502 bar/(L/min)]
a2: [0.0003203862 bar/(L/min)^2, 0.00032197052 bar/(L/min)^2]
b1: [0.0056076087 bar/(L/min), 0.0029623322 bar/(L/min)]
b2: [0.00089868398 bar/(L/min)^2, 0.00087486669 bar/(L/min)^2]
