name: Franka Panda
description: >-
  Franka Emika Panda, 7R (redundant for a 6D task), with the manufacturer's modified DH parameters (Craig's
  convention, the course's DHM): r_1 = 0.333, r_3 = 0.316, a_3 = 0.0825, a_4 = −0.0825, r_5 = 0.384,
  a_6 = 0.088 m, flange 0.107 m on z_7. Joint, speed and acceleration limits of the datasheet; inertial
  parameters approximate (diagonal part of published identified values).
# Inertial parameters, source: the widely used Franka parameter set (masses, centres of mass and inertias of
# franka_ros' franka_description, the "Franka" column of C. Gaz et al., "Dynamic identification of the Franka Emika
# Panda robot with retrieval of feasible parameters using penalty-based optimization", IEEE RA-L 2019), diagonal
# part of each inertia only; reviewed: real bodies, G near each link.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.333, theta: 0.0, q_min: -2.8973, q_max: 2.8973, qd_max: 2.175, qdd_max: 15.0,
     mass: 4.971, com: [0.0039, 0.0021, -0.0476], inertia: [[0.7034, 0, 0], [0, 0.7066, 0], [0, 0, 0.0091]]}
  - {name: q2, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -1.7628, q_max: 1.7628, qd_max: 2.175, qdd_max: 7.5,
     mass: 0.647, com: [-0.0031, -0.0287, 0.0035], inertia: [[0.0080, 0, 0], [0, 0.0281, 0], [0, 0, 0.0260]]}
  - {name: q3, sigma: 0, a: 0.0, alpha: pi/2, r: 0.316, theta: 0.0, q_min: -2.8973, q_max: 2.8973, qd_max: 2.175, qdd_max: 10.0,
     mass: 3.229, com: [0.0275, 0.0393, -0.0665], inertia: [[0.0372, 0, 0], [0, 0.0361, 0], [0, 0, 0.0108]]}
  - {name: q4, sigma: 0, a: 0.0825, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -3.0718, q_max: -0.0698, qd_max: 2.175, qdd_max: 12.5,
     mass: 3.588, com: [-0.0532, 0.1044, 0.0275], inertia: [[0.0259, 0, 0], [0, 0.0195, 0], [0, 0, 0.0283]]}
  - {name: q5, sigma: 0, a: -0.0825, alpha: -pi/2, r: 0.384, theta: 0.0, q_min: -2.8973, q_max: 2.8973, qd_max: 2.61, qdd_max: 15.0,
     mass: 1.226, com: [-0.0120, 0.0411, -0.0384], inertia: [[0.0355, 0, 0], [0, 0.0294, 0], [0, 0, 0.0086]]}
  - {name: q6, sigma: 0, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -0.0175, q_max: 3.7525, qd_max: 2.61, qdd_max: 20.0,
     mass: 1.667, com: [0.0601, -0.0141, -0.0105], inertia: [[0.0020, 0, 0], [0, 0.0040, 0], [0, 0, 0.0054]]}
  - {name: q7, sigma: 0, a: 0.088, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -2.8973, q_max: 2.8973, qd_max: 2.61, qdd_max: 20.0,
     mass: 0.735, com: [0.0105, -0.0043, 0.0616], inertia: [[0.0125, 0, 0], [0, 0.0100, 0], [0, 0, 0.0048]]}
tool: {xyz: [0.0, 0.0, 0.107], rpy: [0, 0, 0]}
