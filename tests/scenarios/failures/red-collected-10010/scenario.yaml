name: seed-10010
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
  x_m: 3.039
  y_m: -0.559
- color: blue
  x_m: 3.88
  y_m: -0.236
- color: blue
  x_m: 2.996
  y_m: 0.479
- color: red
  x_m: 4.436
  y_m: -0.623
- color: red
  x_m: 3.405
  y_m: 0.153
- color: red
  x_m: 4.237
  y_m: 0.309
seed: 10010
