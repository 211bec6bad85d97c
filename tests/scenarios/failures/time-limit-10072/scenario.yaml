name: seed-10072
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
  x_m: 3.986
  y_m: -0.14
- color: blue
  x_m: 3.348
  y_m: -0.657
- color: blue
  x_m: 3.202
  y_m: 0.627
- color: red
  x_m: 4.371
  y_m: -0.83
- color: red
  x_m: 4.225
  y_m: 0.451
- color: red
  x_m: 2.997
  y_m: 0.133
seed: 10072
