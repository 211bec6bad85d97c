# Blue balls against a side wall, in the far corner and at the far wall (each at the field
# rules' 0.5 m): the approach must not run the body into a wall.
name: blues_at_the_walls
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 3.20, y_m: 1.00}
  - {color: blue, x_m: 4.50, y_m: -1.00}
  - {color: blue, x_m: 4.50, y_m: 0.30}
  - {color: red,  x_m: 3.40, y_m: -0.40}
  - {color: red,  x_m: 2.90, y_m: 0.30}
  - {color: red,  x_m: 4.00, y_m: 0.80}
seed: 303
