# The 2019 report's example, reconstructed. The report gives no coordinates, only that the
# greedy robot paid for three dodges where the plan paid for one. This legal layout has that
# property under the 2019 cost model: it is the first one a search over legal arenas found
# (seeded random search, coordinates rounded to 1 cm).
name: report2019
arena: {length_m: 5.0, width_m: 3.0}
start: {x_m: 0.45, y_m: 0.0, yaw_deg: 0.0}
goal: {green: [[0.05, 0.30], [0.05, -0.30]]}
balls:
  - {color: blue, x_m: 3.22, y_m: 0.12}
  - {color: blue, x_m: 4.29, y_m: 0.88}
  - {color: blue, x_m: 4.14, y_m: -0.92}
  - {color: red,  x_m: 4.11, y_m: 0.28}
  - {color: red,  x_m: 2.98, y_m: -0.92}
  - {color: red,  x_m: 3.50, y_m: -0.88}
seed: 2019
