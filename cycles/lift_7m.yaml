# The paper's working cycle (Rahmfeld & Ivantysynova, Fig. 7): the shovel (tool point) lifted vertically over 7 m in
# 10 s. Written in task space; dcsim's inverse kinematics (the same planar-chain kinematics as the model) turns it
# into cylinder references. The shovel stays level; the intermediate boom and the clam are held, so boom, stick and
# tool cylinders move. Velocity profile: raised-cosine ramps of 2 s at both ends (continuous acceleration), constant
# 0.875 m/s in between.
name: lift_7m
description: Shovel lifted vertically 7 m in 10 s (paper Fig. 7)
duration: 10 s
dt: 20 ms                      # output step: Fig. 7 resolution; the IDAS step is set by the error test
task_space:
  path: vertical_lift
  height: 7 m
  motion_time: 10 s
  profile: raised_cosine
  ramp: 2 s
  hold: [intermediate_boom, clam]
  level: shovel
