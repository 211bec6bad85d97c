name: seed-10008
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
  x_m: 4.138
  y_m: -0.824
- color: blue
  x_m: 3.427
  y_m: 0.192
- color: blue
  x_m: 4.467
  y_m: 0.278
- color: red
  x_m: 3.25
  y_m: -0.799
- color: red
  x_m: 3.928
  y_m: 0.106
- color: red
  x_m: 4.202
  y_m: 0.761
seed: 10008
