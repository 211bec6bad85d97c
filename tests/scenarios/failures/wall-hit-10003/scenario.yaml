name: seed-10003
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
  x_m: 3.993
  y_m: -0.99
- color: blue
  x_m: 4.372
  y_m: 0.984
- color: blue
  x_m: 3.427
  y_m: 0.22
- color: red
  x_m: 3.068
  y_m: -0.18
- color: red
  x_m: 2.915
  y_m: 0.802
- color: red
  x_m: 3.915
  y_m: -0.458
seed: 10003
