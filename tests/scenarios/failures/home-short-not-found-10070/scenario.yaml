name: seed-10070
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
  x_m: 4.088
  y_m: 0.881
- color: blue
  x_m: 3.597
  y_m: 0.006
- color: blue
  x_m: 2.858
  y_m: 0.795
- color: red
  x_m: 4.01
  y_m: -0.655
- color: red
  x_m: 3.101
  y_m: -0.178
- color: red
  x_m: 4.326
  y_m: -0.118
seed: 10070
