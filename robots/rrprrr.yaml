name: RRPRRR (Stanford type)
description: >-
  The industrial robot of chapter 4 (Stanford-arm structure): a vertical revolute joint, a shoulder
  revolute joint with an offset r_2 = 0.15 m, a prismatic arm q_3 ∈ [0.2, 0.8] m, and a spherical wrist.
  Base height 0.4 m; tool point r_7 = 0.1 m on z_6.
# Inertial parameters, source: illustrative values for the chapter 4 example (no real robot): the prismatic boom
# has G 0.3 m behind O_3 (it slides through the shoulder); reviewed: real bodies, G within reach of each link.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.4, theta: 0.0, q_min: -2.8, q_max: 2.8, qd_max: 1.5, qdd_max: 4.0,
     mass: 9.0, com: [0.0, 0.0, -0.1], inertia: [[0.07, 0, 0], [0, 0.07, 0], [0, 0, 0.03]]}
  - {name: q2, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.15, theta: 0.0, q_min: -1.9, q_max: 1.9, qd_max: 1.5, qdd_max: 4.0,
     mass: 6.0, com: [0.0, 0.0, -0.05], inertia: [[0.03, 0, 0], [0, 0.03, 0], [0, 0, 0.02]]}
  - {name: q3, sigma: 1, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: 0.2, q_max: 0.8, qd_max: 0.5, qdd_max: 2.0,
     mass: 4.0, com: [0.0, 0.0, -0.3], inertia: [[0.12, 0, 0], [0, 0.12, 0], [0, 0, 0.005]]}
  - {name: q4, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 3.0, qdd_max: 8.0,
     mass: 1.0, com: [0.0, 0.0, -0.03], inertia: [[0.002, 0, 0], [0, 0.002, 0], [0, 0, 0.001]]}
  - {name: q5, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -2.0, q_max: 2.0, qd_max: 3.0, qdd_max: 8.0,
     mass: 0.6, com: [0.0, 0.0, 0.0], inertia: [[0.0008, 0, 0], [0, 0.0008, 0], [0, 0, 0.0005]]}
  - {name: q6, sigma: 0, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.3, com: [0.0, 0.0, 0.04], inertia: [[0.0002, 0, 0], [0, 0.0002, 0], [0, 0, 0.0001]]}
tool: {xyz: [0.0, 0.0, 0.1], rpy: [0, 0, 0]}
