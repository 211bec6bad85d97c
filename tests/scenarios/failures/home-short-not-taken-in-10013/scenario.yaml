name: seed-10013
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
  x_m: 3.544
  y_m: -0.49
- color: blue
  x_m: 3.038
  y_m: 0.704
- color: blue
  x_m: 4.031
  y_m: -0.14
- color: red
  x_m: 3.89
  y_m: 0.89
- color: red
  x_m: 4.368
  y_m: 0.318
- color: red
  x_m: 4.305
  y_m: -0.97
seed: 10013
