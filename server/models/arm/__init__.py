"""Serial manipulators, one module per model of the course:

- :mod:`.geometric`             forward geometric model (MGD): T_{i-1,i}, T_{0,n}, the tool frame, X (ch. 3)
- :mod:`.inverse_geometric`     inverse geometric model (MGI): closed form and numeric (ch. 4, 6)
- :mod:`.inverse_closed_form`   the closed-form families recognised from the DHM table (ch. 4)
- :mod:`.batch`                 many configurations or targets at once: J of each, the MGI of each
- :mod:`.differential`          Jacobians, singularities, ellipsoids, statics, the MDI, redundancy (ch. 5–7)
- :mod:`.trajectory_joint`      joint-space trajectories: polynomials, trapezoids, synchronisation (ch. 8)
- :mod:`.trajectory_cartesian`  straight lines with via points, orientation interpolation (ch. 8)
- :mod:`.dynamics`              Euler–Lagrange A(q), C(q, q̇), g(q), friction, inverse and direct dynamics (ch. 9)
"""
