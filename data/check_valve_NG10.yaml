# Fitted by dcsim.losses.fitting from data/check_valve_NG10.csv
# pilot operated check valve dp(Q) fitted to data/check_valve_NG10.csv: 60 points, 10 parameters
#   dp_normal: R2 = 0.99872, RMS = 0.02792 bar, worst error 0.07737 bar (measured 2.761 bar) at Q = 36 L/min, T = 40 degC
#   dp_reverse: R2 = 0.99914, RMS = 0.02405 bar, worst error -0.07495 bar (measured 1.874 bar) at Q = 48 L/min, T = 40 degC
model: pilot operated check valve, dp(Q) polynomials per direction (paper Fig. 6), dcsim.losses.check_valve
source: fitted to data/check_valve_NG10.csv
open_width: 0.05 bar
reg_width: 0.01 bar
temperatures: [40.05 degC, 60.05 degC]
p_open: [1.5515736 bar, 1.4731065 bar]
a1: [0.022606486 bar/(L/min), 0.024366565 bar/(L/min)]
a2: [0.00036503091 bar/(L/min)^2, 0.00029869011 bar/(L/min)^2]
b1: [0.0056075667 bar/(L/min), 0.0029622772 bar/(L/min)]
b2: [0.00066394863 bar/(L/min)^2, 0.00064323279 bar/(L/min)^2]
