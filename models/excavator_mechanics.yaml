mechanics:
  gravity: 9.81 m/s**2
  links:
    boom:
      joint: [0.40 m, 2.10 m]
      com: [2.40 m, 0.30 m]
      mass: 3000 kg
      inertia: 7500 kg m**2
      angle_offset: 0 deg
    intermediate_boom:
      joint: [5.20 m, 0.00 m]
      com: [1.30 m, 0.10 m]
      mass: 1500 kg
      inertia: 1100 kg m**2
      angle_offset: 0 deg
    stick:
      joint: [2.80 m, 0.00 m]
      com: [1.20 m, 0.15 m]
      mass: 1400 kg
      inertia: 1400 kg m**2
      angle_offset: 0 deg
    shovel:
      joint: [3.20 m, 0.00 m]
      com: [0.30 m, -0.55 m]
      mass: 1000 kg
      inertia: 350 kg m**2
      angle_offset: 0 deg
    clam:
      joint: [0.85 m, 0.20 m]
      com: [0.05 m, -0.75 m]
      mass: 300 kg
      inertia: 60 kg m**2
      angle_offset: 0 deg
  actuators:
    boom_left: &boom_cylinder
      group: boom
      a: {body: base, point: [1.10 m, 1.40 m]}
      b: {body: boom, point: [2.80 m, -0.50 m]}
      cylinder: {bore: 140 mm, rod: 100 mm, stroke: 1.35 m, retracted_length: 2.05 m}
    boom_right: *boom_cylinder
    intermediate_left: &intermediate_cylinder
      group: intermediate
      a: {body: boom, point: [2.70 m, -0.50 m]}
      b: {body: intermediate_boom, point: [0.50 m, -0.50 m]}
      cylinder: {bore: 130 mm, rod: 90 mm, stroke: 1.20 m, retracted_length: 1.90 m}
    intermediate_right: *intermediate_cylinder
    stick:
      a: {body: intermediate_boom, point: [0.10 m, 0.90 m]}
      b: {body: stick, point: [-0.75 m, 0.80 m]}
      cylinder: {bore: 150 mm, rod: 105 mm, stroke: 1.60 m, retracted_length: 2.30 m}
    tool:
      a: {body: stick, point: [1.10 m, 0.40 m]}
      b: {body: shovel, point: [0.40 m, 0.40 m]}
      cylinder: {bore: 130 mm, rod: 90 mm, stroke: 1.05 m, retracted_length: 1.60 m}
    clam:
      a: {body: shovel, point: [-0.25 m, 0.05 m]}
      b: {body: clam, point: [-0.10 m, -0.45 m]}
      cylinder: {bore: 100 mm, rod: 70 mm, stroke: 0.40 m, retracted_length: 0.94 m}
  payload: {body: shovel, point: [0.45 m, -0.65 m], mass: 0 kg}
  start_pose:
    boom: 34 deg
    intermediate_boom: -43 deg
    stick: -75 deg
    shovel: 84 deg
    clam: 0 deg
