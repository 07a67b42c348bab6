name: Stäubli TX2-60
description: >-
  6R industrial arm with a spherical wrist, dimensions from the datasheet of chapter 1: arm a_2 = 0.290 m and
  forearm r_4 = 0.310 m (R.M = 600 mm between axes 1 and 5; R.b = 310 mm between axes 3 and 5), a 0.020 m
  offset r_3, a 0.070 m flange (670 mm between axes 1 and 6), shoulder height 0.375 m; joint ranges and
  maximum speeds of the datasheet. The zero configuration has the arm upright. Masses approximate (52 kg total).
# Inertial parameters, source: estimated, not published by Stäubli: the datasheet's total mass (52 kg) spread over
# the links, inertias of boxes and cylinders of the link sizes; reviewed: real bodies, G near each link.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.375, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 7.592, qdd_max: 20.0,
     mass: 14.0, com: [0.0, 0.0, -0.15], inertia: [[0.25, 0, 0], [0, 0.25, 0], [0, 0, 0.12]]}
  - {name: q2, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: -pi/2, q_min: -2.2253, q_max: 2.2253, qd_max: 7.156, qdd_max: 20.0,
     mass: 10.0, com: [0.145, 0.0, 0.12], inertia: [[0.06, 0, 0], [0, 0.14, 0], [0, 0, 0.12]]}
  - {name: q3, sigma: 0, a: 0.29, alpha: 0.0, r: 0.02, theta: pi/2, q_min: -2.4871, q_max: 2.4871, qd_max: 9.425, qdd_max: 25.0,
     mass: 6.0, com: [0.0, -0.02, 0.0], inertia: [[0.03, 0, 0], [0, 0.02, 0], [0, 0, 0.03]]}
  - {name: q4, sigma: 0, a: 0.0, alpha: pi/2, r: 0.31, theta: 0.0, q_min: -4.7124, q_max: 4.7124, qd_max: 17.366, qdd_max: 40.0,
     mass: 3.0, com: [0.0, 0.0, -0.12], inertia: [[0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.004]]}
  - {name: q5, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -2.1118, q_max: 2.3126, qd_max: 18.588, qdd_max: 40.0,
     mass: 1.2, com: [0.0, 0.0, 0.0], inertia: [[0.002, 0, 0], [0, 0.002, 0], [0, 0, 0.0015]]}
  - {name: q6, sigma: 0, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -4.7124, q_max: 4.7124, qd_max: 25.220, qdd_max: 60.0,
     mass: 0.3, com: [0.0, 0.0, 0.05], inertia: [[0.0002, 0, 0], [0, 0.0002, 0], [0, 0, 0.0001]]}
tool: {xyz: [0.0, 0.0, 0.07], rpy: [0, 0, 0]}
