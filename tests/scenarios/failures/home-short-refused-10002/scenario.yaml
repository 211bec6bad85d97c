name: seed-10002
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
  x_m: 3.392
  y_m: 0.317
- color: blue
  x_m: 3.375
  y_m: -0.302
- color: blue
  x_m: 4.238
  y_m: 0.455
- color: red
  x_m: 4.386
  y_m: -0.995
- color: red
  x_m: 4.408
  y_m: -0.454
- color: red
  x_m: 3.306
  y_m: 0.89
seed: 10002
