# A red ball at the basket's mouth, beside the way out and the way home (nearer the start
# than the field rules allow, on purpose): squaring up on the green balls must not run
# over it.
name: red_at_the_basket
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 3.30, y_m: 0.70}
  - {color: blue, x_m: 4.00, y_m: -0.50}
  - {color: blue, x_m: 3.00, y_m: -0.30}
  - {color: red,  x_m: 0.90, y_m: 0.50}
  - {color: red,  x_m: 3.70, y_m: 0.20}
  - {color: red,  x_m: 2.30, y_m: 1.00}
seed: 305
