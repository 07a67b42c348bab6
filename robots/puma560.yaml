name: Puma 560
description: >-
  Unimation Puma 560 in Craig's modified DH convention (Introduction to Robotics, ch. 3): a_2 = 0.4318 m,
  r_3 = 0.15005 m, a_3 = 0.0203 m, r_4 = 0.4318 m, spherical wrist; R_0 at the shoulder. Inertial parameters of
  Armstrong, Khatib and Burdick (1986) in the link frames.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -2.7925, q_max: 2.7925, qd_max: 3.0, qdd_max: 6.0,
     mass: 0.0, com: [0.0, 0.0, 0.0], inertia: [[0.0, 0, 0], [0, 0.0, 0], [0, 0, 0.35]]}
  - {name: q2, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -3.927, q_max: 0.7854, qd_max: 3.0, qdd_max: 6.0,
     mass: 17.4, com: [0.068, 0.006, -0.016], inertia: [[0.13, 0, 0], [0, 0.524, 0], [0, 0, 0.539]]}
  - {name: q3, sigma: 0, a: 0.4318, alpha: 0.0, r: 0.15005, theta: 0.0, q_min: -0.7854, q_max: 3.927, qd_max: 3.0, qdd_max: 6.0,
     mass: 4.8, com: [0.0, -0.07, 0.014], inertia: [[0.066, 0, 0], [0, 0.0125, 0], [0, 0, 0.086]]}
  - {name: q4, sigma: 0, a: 0.0203, alpha: -pi/2, r: 0.4318, theta: 0.0, q_min: -1.9199, q_max: 2.9671, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.82, com: [0.0, 0.0, -0.019], inertia: [[0.0018, 0, 0], [0, 0.0018, 0], [0, 0, 0.0013]]}
  - {name: q5, sigma: 0, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -1.7453, q_max: 1.7453, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.34, com: [0.0, 0.0, 0.0], inertia: [[0.0003, 0, 0], [0, 0.0003, 0], [0, 0, 0.0004]]}
  - {name: q6, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -4.6426, q_max: 4.6426, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.09, com: [0.0, 0.0, 0.032], inertia: [[0.00015, 0, 0], [0, 0.00015, 0], [0, 0, 0.00004]]}
tool: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}
