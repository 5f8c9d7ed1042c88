# Both LS actuators lift at once and lower again, open loop, with raised-cosine velocity ramps (1 s):
# rest 0-0.5 s; accelerate 0.5-1.5 s; constant velocity 1.5-3.5 s (heavy 0.15 m/s, light 0.20 m/s); decelerate
# 3.5-4.5 s; rest; accelerate downwards 5.5-6.5 s; constant 6.5-8 s (heavy -0.12 m/s, light -0.15 m/s);
# decelerate 8-9 s; rest to 10 s. Strokes: heavy +0.45 m / -0.30 m, light +0.60 m / -0.375 m from x0 = 50 mm.
name: ls_two_lift
description: Simultaneous lift and lowering of a heavy (3000 kg) and a light (800 kg) load, open loop
duration: 10 s
dt: 5 ms
signals:
  ff_h.v_ref:
    type: sum
    terms:
      - {type: ramp, from: 0 m/s, to: 0.15 m/s, start: 0.5 s, duration: 1 s}
      - {type: ramp, from: 0 m/s, to: -0.15 m/s, start: 3.5 s, duration: 1 s}
      - {type: ramp, from: 0 m/s, to: -0.12 m/s, start: 5.5 s, duration: 1 s}
      - {type: ramp, from: 0 m/s, to: 0.12 m/s, start: 8 s, duration: 1 s}
  ff_l.v_ref:
    type: sum
    terms:
      - {type: ramp, from: 0 m/s, to: 0.20 m/s, start: 0.5 s, duration: 1 s}
      - {type: ramp, from: 0 m/s, to: -0.20 m/s, start: 3.5 s, duration: 1 s}
      - {type: ramp, from: 0 m/s, to: -0.15 m/s, start: 5.5 s, duration: 1 s}
      - {type: ramp, from: 0 m/s, to: 0.15 m/s, start: 8 s, duration: 1 s}
