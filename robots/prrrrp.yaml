name: PRRRRP
description: >-
  The worked example of chapter 3 (T_{0,6} with D_1..D_8 and the MGD algorithm): a vertical prismatic
  joint, a vertical revolute joint, then R(α_2 = π/2, a_2), R(a_3), R(α_4 = π/2) and a prismatic joint
  along z_5; tool point O_7 at r_7 on z_6. a_2 = 0.3 m, a_3 = 0.25 m, r_7 = 0.1 m.
# Inertial parameters, source: illustrative values for the chapter 3 example (no real robot): link 3 a rod of
# a_3 = 0.25 m with G at mid-length, the others compact bodies; reviewed: real bodies, G near each link.
joints:
  - {name: q1, sigma: 1, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: 0.0, q_max: 0.5, qd_max: 0.5, qdd_max: 2.0,
     mass: 5.0, com: [0.0, 0.0, -0.1], inertia: [[0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.02]]}
  - {name: q2, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 2.0, qdd_max: 6.0,
     mass: 3.0, com: [0.0, 0.0, 0.0], inertia: [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]}
  - {name: q3, sigma: 0, a: 0.3, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -2.5, q_max: 2.5, qd_max: 2.0, qdd_max: 6.0,
     mass: 2.0, com: [0.125, 0.0, 0.0], inertia: [[0.001, 0, 0], [0, 0.0109, 0], [0, 0, 0.0109]]}
  - {name: q4, sigma: 0, a: 0.25, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -2.5, q_max: 2.5, qd_max: 3.0, qdd_max: 8.0,
     mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [[0.002, 0, 0], [0, 0.002, 0], [0, 0, 0.002]]}
  - {name: q5, sigma: 0, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -2.5, q_max: 2.5, qd_max: 3.0, qdd_max: 8.0,
     mass: 0.5, com: [0.0, 0.0, 0.0], inertia: [[0.0005, 0, 0], [0, 0.0005, 0], [0, 0, 0.0005]]}
  - {name: q6, sigma: 1, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: 0.0, q_max: 0.2, qd_max: 0.3, qdd_max: 1.0,
     mass: 0.3, com: [0.0, 0.0, -0.05], inertia: [[0.00025, 0, 0], [0, 0.00025, 0], [0, 0, 0.00002]]}
tool: {xyz: [0.0, 0.0, 0.1], rpy: [0, 0, 0]}
