# Two blue balls in line behind a red one, straight out from the start: the nearest blue is
# hidden behind the red ball at first, the farther one behind both.
name: blues_in_line_behind_a_red
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 3.70, y_m: 0.00}
  - {color: blue, x_m: 4.30, y_m: 0.00}
  - {color: blue, x_m: 3.30, y_m: -0.90}
  - {color: red,  x_m: 3.10, y_m: 0.00}
  - {color: red,  x_m: 3.90, y_m: 0.80}
  - {color: red,  x_m: 4.20, y_m: -0.70}
seed: 304
