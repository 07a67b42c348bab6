name: Puma 560
description: >-
  Unimation Puma 560 in Craig's modified DH convention (Introduction to Robotics, ch. 3): a_2 = 0.4318 m,
  r_3 = 0.15005 m, a_3 = 0.0203 m, r_4 = 0.4318 m, spherical wrist; R_0 at the shoulder. Inertial parameters of
  Armstrong, Khatib and Burdick (1986), moved from their link frames into these (see the comments below).
# Inertial parameters, source: B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and inertial
# parameters of the PUMA 560 arm", IEEE ICRA 1986 (AKB; numbers as tabulated by P. Corke and B. Armstrong-Hélouvry,
# "A search for consensus among model parameters reported for the PUMA 560 robot", ICRA 1994). AKB use modified DH
# frames too, with d_2 = 0.2435, d_3 = -0.0934, a_3 = -0.0203, α_3 = +π/2, d_4 = 0.4331 m; frame change to these:
#   R_1: identical. AKB give link 1 only I_zz = 0.35; I_xx = I_yy = 0.175 make it a real body (a disc) and are
#     never felt (link 1 turns about z_1 only).
#   R_2(AKB) = R_2 · Trans(z, 0.2435): com z −0.016 → 0.2275; axes unchanged.
#   R_3(AKB) = R_3 · Rot(z, π) (AKB's x_3 points the other way, a_3 < 0): com (0, −0.070, 0.014) → (0, 0.070, 0.014);
#     a diagonal inertia is unchanged by Rot(z, π). I_zz = 0.086 as the toolbox has it, though it exceeds
#     I_xx + I_yy = 0.0785 (no rigid body does; Corke's AKB transcription mdl_puma560akb has 0.066): to be settled.
#   R_4(AKB) = R_4 · Rot(z, π), both at the wrist centre: com (0, 0, −0.019) (on z_4, towards the elbow) unchanged.
#   R_5, R_6: the same axes; the com of link 6 (0, 0, 0.032) lies on z_6 towards the flange.
# Checked against the Robotics Toolbox for Python 1.5.0, models.DH.Puma560() (tests/models/test_preset_inertia.py):
# g(q) and A(q) agree, except that its link-4 com sits 0.019 m on the other side of the wrist centre.
joints:
  - {name: q1, sigma: 0, a: 0.0, alpha: 0.0, r: 0.0, theta: 0.0, q_min: -2.7925, q_max: 2.7925, qd_max: 3.0, qdd_max: 6.0,
     mass: 0.0, com: [0.0, 0.0, 0.0], inertia: [[0.175, 0, 0], [0, 0.175, 0], [0, 0, 0.35]]}
  - {name: q2, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -3.927, q_max: 0.7854, qd_max: 3.0, qdd_max: 6.0,
     mass: 17.4, com: [0.068, 0.006, 0.2275], inertia: [[0.13, 0, 0], [0, 0.524, 0], [0, 0, 0.539]]}
  - {name: q3, sigma: 0, a: 0.4318, alpha: 0.0, r: 0.15005, theta: 0.0, q_min: -0.7854, q_max: 3.927, qd_max: 3.0, qdd_max: 6.0,
     mass: 4.8, com: [0.0, 0.07, 0.014], inertia: [[0.066, 0, 0], [0, 0.0125, 0], [0, 0, 0.086]]}
  - {name: q4, sigma: 0, a: 0.0203, alpha: -pi/2, r: 0.4318, theta: 0.0, q_min: -1.9199, q_max: 2.9671, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.82, com: [0.0, 0.0, -0.019], inertia: [[0.0018, 0, 0], [0, 0.0018, 0], [0, 0, 0.0013]]}
  - {name: q5, sigma: 0, a: 0.0, alpha: pi/2, r: 0.0, theta: 0.0, q_min: -1.7453, q_max: 1.7453, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.34, com: [0.0, 0.0, 0.0], inertia: [[0.0003, 0, 0], [0, 0.0003, 0], [0, 0, 0.0004]]}
  - {name: q6, sigma: 0, a: 0.0, alpha: -pi/2, r: 0.0, theta: 0.0, q_min: -4.6426, q_max: 4.6426, qd_max: 4.0, qdd_max: 10.0,
     mass: 0.09, com: [0.0, 0.0, 0.032], inertia: [[0.00015, 0, 0], [0, 0.00015, 0], [0, 0, 0.00004]]}
tool: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}
