name: Planar 2R
description: >-
  Two revolute joints with parallel vertical axes (l1 = 0.4 m, l2 = 0.3 m); the tool point O_3 sits
  l2 along x_2. Uniform rods of 2 kg and 1.5 kg. The classic exercise of chapters 3 to 9.
# Inertial parameters, source: computed for this exercise (no real robot): uniform solid cylinders of radius
# 0.03 m, I_xx = m·ρ²/2, I_yy = I_zz = m·(3ρ² + l²)/12 about G at mid-length; reviewed: real bodies, G on the link.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 3.0, qdd_max: 10.0,
     mass: 2.0, com: [0.2, 0.0, 0.0], inertia: [[0.0009, 0, 0], [0, 0.02712, 0], [0, 0, 0.02712]]}
  - {name: q2, sigma: 0, a: 0.4, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 3.0, qdd_max: 10.0,
     mass: 1.5, com: [0.15, 0.0, 0.0], inertia: [[0.000675, 0, 0], [0, 0.0115875, 0], [0, 0, 0.0115875]]}
tool: {xyz: [0.3, 0.0, 0.0], rpy: [0, 0, 0]}
