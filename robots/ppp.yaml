name: PPP cartesian
description: >-
  Three orthogonal prismatic joints (gantry): q_1 along z_0, q_2 along y_0, q_3 along x_0 at the zero
  configuration. Each carriage is a point-like mass on its own slide.
# Inertial parameters, source: illustrative values for the course's exercise (no real robot): point-like carriages
# with small isotropic inertias; reviewed: real bodies (tests/models/test_preset_inertia.py).
joints:
  - {name: q1, sigma: 1, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: 0.0, q_max: 0.6, qd_max: 0.5, qdd_max: 2.0,
     mass: 6.0, com: [0.0, 0.0, 0.0], inertia: [[0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.02]]}
  - {name: q2, sigma: 1, a: 0.0, alpha: -pi/2, r: 0.0, theta: -pi/2, q_min: 0.0, q_max: 0.6, qd_max: 0.5, qdd_max: 2.0,
     mass: 4.0, com: [0.0, 0.0, 0.0], inertia: [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]}
  - {name: q3, sigma: 1, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: 0.0, q_max: 0.6, qd_max: 0.5, qdd_max: 2.0,
     mass: 2.0, com: [0.0, 0.0, 0.0], inertia: [[0.005, 0, 0], [0, 0.005, 0], [0, 0, 0.005]]}
tool: {xyz: [0.0, 0.0, 0.05], rpy: [0, 0, 0]}
