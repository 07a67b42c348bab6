name: SCARA (RRPR)
description: >-
  Selective Compliance Assembly Robot Arm: two revolute joints with vertical axes (a_1 = 0.325 m,
  a_2 = 0.275 m), a prismatic quill pointing down (α_2 = π, q_3 ∈ [0, 0.2] m) and a revolute wrist.
  Column height r_1 = 0.4 m.
# Inertial parameters, source: illustrative values (no manufacturer's data): arms with G near mid-length, a thin
# quill; reviewed: real bodies, G on each link (tests/models/test_preset_inertia.py).
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.4, theta: 0.0, q_min: -2.6, q_max: 2.6, qd_max: 6.0, qdd_max: 20.0,
     mass: 8.0, com: [0.16, 0.0, 0.0], inertia: [[0.01, 0, 0], [0, 0.08, 0], [0, 0, 0.08]]}
  - {name: q2, sigma: 0, a: 0.325, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -2.5, q_max: 2.5, qd_max: 6.0, qdd_max: 20.0,
     mass: 5.0, com: [0.14, 0.0, 0.0], inertia: [[0.006, 0, 0], [0, 0.035, 0], [0, 0, 0.035]]}
  - {name: q3, sigma: 1, a: 0.275, alpha: pi, r: 0.0, theta: 0.0, q_min: 0.0, q_max: 0.2, qd_max: 1.0, qdd_max: 5.0,
     mass: 1.5, com: [0.0, 0.0, -0.1], inertia: [[0.005, 0, 0], [0, 0.005, 0], [0, 0, 0.0002]]}
  - {name: q4, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 10.0, qdd_max: 40.0,
     mass: 0.5, com: [0.0, 0.0, 0.02], inertia: [[0.0003, 0, 0], [0, 0.0003, 0], [0, 0, 0.0002]]}
tool: {xyz: [0.0, 0.0, 0.05], rpy: [0, 0, 0]}
