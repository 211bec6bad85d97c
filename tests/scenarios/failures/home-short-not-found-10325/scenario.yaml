name: seed-10325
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
  x_m: 3.349
  y_m: 0.287
- color: blue
  x_m: 4.314
  y_m: 0.34
- color: blue
  x_m: 4.273
  y_m: -0.312
- color: red
  x_m: 3.899
  y_m: -0.829
- color: red
  x_m: 3.393
  y_m: -0.35
- color: red
  x_m: 2.947
  y_m: -0.872
seed: 10325
