"""Bounds on the work one request may ask for. The API states them in its schema and refuses
a request over a bound before any work starts; the models enforce them too."""

MAX_JOINTS = 32             # joints in one serial chain
MAX_MAGNITUDE = 1e6         # |value| of any length (m), angle (rad), joint value, mass or inertia in a robot or q
MAX_BATCH = 100_000         # configurations in one batched forward model
MAX_SAMPLES = 200_000       # samples in one trajectory
MAX_TRAJECTORY_VALUES = 500_000  # values of one sampled trajectory array (samples × axes, for each of q, q̇, q̈, ...)
MAX_SIMULATION_STEPS = 20_000  # steps of one simulation (each step integrates the model; the answer holds every step)
MAX_ITERATIONS = 10_000     # iterations of one numeric solve
MAX_RESTARTS = 50           # random restarts of one numeric IK
MAX_URDF_BYTES = 2_000_000  # size of an uploaded URDF document
MAX_URDF_ELEMENTS = 1_000   # links, and joints, of one URDF document
MAX_WAYPOINTS = 1_000       # waypoints of one mobile-robot reference path
MAX_WHEELS = 32             # wheels of one steerable-wheel robot
MAX_CHRISTOFFEL_JOINTS = 12 # joints of a robot whose Christoffel symbols (n³ values) are served
MAX_IK_SAMPLES = 5_000      # inverse-model solves (samples) of one Cartesian trajectory
MAX_DURATION = 1e6           # s: the longest Cartesian motion (about 11.6 days)
MAX_PATH_ITERATIONS = 200_000  # numeric-IK iterations of all the samples of one Cartesian trajectory together
MAX_SYMBOLIC_JOINTS = 8     # joints of a robot whose T_{0,n}, J or Paul equations are derived symbolically
MAX_SYMBOLIC_DYNAMICS_JOINTS = 3  # joints of a robot whose dynamic model is derived symbolically (Lagrange)
SYMBOLIC_TIMEOUT_S = 20.0   # wall-clock bound of one symbolic derivation (its worker is killed beyond)
MAX_SYMBOLIC_WORKERS = 2    # symbolic derivations running at once (each in its own subprocess)
MAX_WORKSPACE_SAMPLES = 20_000  # configurations sampled for one workspace (each: a forward model and a Jacobian)
WORKSPACE_OPTIMIZER_STARTS = 3  # best samples each envelope figure is refined from (local optimisations)
WORKSPACE_OPTIMIZER_ITERATIONS = 100  # L-BFGS-B iterations of one envelope refinement
WORKSPACE_SECTION_BINS = 64  # height bands of the outline of the section through z_0
MAX_JOINT_VIA_POINTS = 100  # via points of one joint-space trajectory (q_0 → q_1 → … → q_f)
MAX_SIMULATION_SAMPLES = 20_001  # samples one simulation returns (every k-th step, k = output_dt / dt, and the last)
MAX_SIMULATION_WORK = 600_000    # state values one simulation integrates: steps × state size (x, y, θ[, φ]; q, q̇)
MAX_IK_BATCH = 10_000       # targets of one batched MGI
MAX_IK_BATCH_ITERATIONS = 2_000_000  # iterations one batched MGI may ask for: targets × (restarts + 1) × max_iterations
WORKER_NICENESS = 10        # CPU priority a worker process (batch, symbolic) gives up to the process that asked
