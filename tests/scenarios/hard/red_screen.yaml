# A screen of three red balls between the blue balls and the basket: the way home crosses
# it. A reflex that dodges the red ball in front of it steps into the next one's lane (the
# livelock of the robustness issue); a route around all three goes through a gap or past
# an end of the screen.
name: red_screen
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 4.00, y_m: 0.60}
  - {color: blue, x_m: 4.20, y_m: -0.40}
  - {color: blue, x_m: 3.60, y_m: 0.00}
  - {color: red,  x_m: 3.00, y_m: -0.60}
  - {color: red,  x_m: 3.00, y_m: 0.00}
  - {color: red,  x_m: 3.00, y_m: 0.60}
seed: 301
