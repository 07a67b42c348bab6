name: RRP
description: >-
  The URDF example of chapter 3 (robots/rrp.urdf) as a DHM table: two revolute joints with parallel z axes
  (r_1 = 0.129 m, a_1 = 0.120 m) then a prismatic joint along z (a_2 = 0.130 m, q_3 ∈ [−0.15, 0] m).
# Inertial parameters, source: illustrative values for the chapter 3 URDF example (no real robot): thin links
# with G near mid-length, the prismatic quill G 0.075 m down z_3; reviewed: real bodies, G near each link.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.129, theta: 0.0, q_min: -3.14, q_max: 3.14, qd_max: 2.0, qdd_max: 5.0,
     mass: 1.0, com: [0.06, 0.0, 0.0], inertia: [[0.0004, 0, 0], [0, 0.0014, 0], [0, 0, 0.0014]]}
  - {name: q2, sigma: 0, a: 0.12, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -3.14, q_max: 3.14, qd_max: 2.0, qdd_max: 5.0,
     mass: 0.8, com: [0.065, 0.0, 0.0], inertia: [[0.0003, 0, 0], [0, 0.0012, 0], [0, 0, 0.0012]]}
  - {name: q3, sigma: 1, a: 0.13, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -0.15, q_max: 0.0, qd_max: 0.2, qdd_max: 1.0,
     mass: 0.3, com: [0.0, 0.0, -0.075], inertia: [[0.00057, 0, 0], [0, 0.00057, 0], [0, 0, 0.00002]]}
tool: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}
