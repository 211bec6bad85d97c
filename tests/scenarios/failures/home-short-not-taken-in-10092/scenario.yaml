name: seed-10092
arena:
  length_m: 5.0
  width_m: 3.0
start:
  x_m: 0.45
  y_m: 0.0
  yaw_deg: 0.0
goal:
  green:
  - - 0.05
    - 0.3
  - - 0.05
    - -0.3
balls:
- color: blue
  x_m: 3.762
  y_m: 0.307
- color: blue
  x_m: 3.284
  y_m: -0.333
- color: blue
  x_m: 4.436
  y_m: -0.869
- color: red
  x_m: 4.296
  y_m: 0.415
- color: red
  x_m: 3.116
  y_m: 0.929
- color: red
  x_m: 2.753
  y_m: -0.993
seed: 10092
