name: Planar 3R
description: >-
  Three revolute joints with parallel vertical axes (0.4 m, 0.3 m, 0.2 m): redundant for a planar position
  task (2 coordinates, 3 joints), not for position plus orientation in the plane.
# Inertial parameters, source: computed for this exercise (no real robot): uniform solid cylinders of radius
# 0.03 m, I_xx = m·ρ²/2, I_yy = I_zz = m·(3ρ² + l²)/12 about G at mid-length; reviewed: real bodies, G on the link.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 3.0, qdd_max: 10.0,
     mass: 2.0, com: [0.2, 0.0, 0.0], inertia: [[0.0009, 0, 0], [0, 0.02712, 0], [0, 0, 0.02712]]}
  - {name: q2, sigma: 0, a: 0.4, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 3.0, qdd_max: 10.0,
     mass: 1.5, com: [0.15, 0.0, 0.0], inertia: [[0.000675, 0, 0], [0, 0.0115875, 0], [0, 0, 0.0115875]]}
  - {name: q3, sigma: 0, a: 0.3, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -pi, q_max: pi, qd_max: 4.0, qdd_max: 12.0,
     mass: 1.0, com: [0.1, 0.0, 0.0], inertia: [[0.00045, 0, 0], [0, 0.0035583, 0], [0, 0, 0.0035583]]}
tool: {xyz: [0.2, 0.0, 0.0], rpy: [0, 0, 0]}
