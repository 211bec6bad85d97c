name: seed-11453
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
  x_m: 3.815
  y_m: -0.75
- color: blue
  x_m: 3.458
  y_m: 0.588
- color: blue
  x_m: 3.829
  y_m: -0.144
- color: red
  x_m: 4.466
  y_m: -0.034
- color: red
  x_m: 3.339
  y_m: -0.368
- color: red
  x_m: 4.134
  y_m: 0.789
seed: 11453
