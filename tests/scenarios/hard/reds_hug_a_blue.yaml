# Three red balls hug one blue ball at the field rules' 0.5 m: the only way in is the gap
# left open, and a push that strays touches red.
name: reds_hug_a_blue
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 3.60, y_m: 0.20}
  - {color: blue, x_m: 2.90, y_m: -0.90}
  - {color: blue, x_m: 4.40, y_m: -0.70}
  - {color: red,  x_m: 3.60, y_m: 0.70}
  - {color: red,  x_m: 3.60, y_m: -0.30}
  - {color: red,  x_m: 4.10, y_m: 0.20}
seed: 302
