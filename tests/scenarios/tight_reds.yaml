# A second layout with the 2019 report's property (greedy pays three dodges, the plan one),
# from the same search as report2019.yaml. Red balls crowd every blue one. Rendered, the controller
# once touched a red ball here; tests/trees/test_mission.py checks it succeeds in both worlds.
name: tight_reds
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 4.30, y_m: -0.47}
  - {color: blue, x_m: 3.34, y_m: 0.76}
  - {color: blue, x_m: 3.67, y_m: -0.67}
  - {color: red,  x_m: 3.48, y_m: -0.11}
  - {color: red,  x_m: 2.81, y_m: 0.86}
  - {color: red,  x_m: 2.99, y_m: 0.28}
seed: 2019
