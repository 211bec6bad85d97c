name: seed-10139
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
  x_m: 3.452
  y_m: 0.367
- color: blue
  x_m: 4.221
  y_m: 0.856
- color: blue
  x_m: 3.514
  y_m: -0.783
- color: red
  x_m: 4.292
  y_m: 0.342
- color: red
  x_m: 2.873
  y_m: 0.863
- color: red
  x_m: 4.251
  y_m: -0.846
seed: 10139
