"""Dynamic model (chapter 9): τ = A(q)·q̈ + C(q, q̇)·q̇ + g(q) + F_v·q̇ + F_s·sgn(q̇) + Jᵀ(q)·F_e.

Units: SI (rad or m for q, N·m or N for τ); "world" is R_0 placed by ``robot.base``; the gravity vector
g₀ (m/s², world axes, default [0, 0, −9.81]) points down.

Inertial parameters of body i (``Joint.mass`` m_i, ``Joint.com`` O_{G_i} in R_i, ``Joint.inertia`` I_i
about G_i in R_i axes), friction of joint i (``Joint.fv`` F_v, ``Joint.fs`` F_s).

Derivation (Euler–Lagrange, course §9.2; signs re-derived, see the notes below):
    K = ½ Σ_i (m_i v_iᵀv_i + ω_iᵀ I_i⁰ ω_i),  v_i = J_vi q̇ (velocity of G_i), ω_i = J_ωi q̇, world axes,
        I_i⁰ = R_{0,i} I_i R_{0,i}ᵀ (inertia in world axes, so that it matches J_ωi) ⇒
    A(q) = Σ_i m_i J_viᵀ J_vi + J_ωiᵀ I_i⁰ J_ωi                                       (symmetric, > 0)
    V(q) = −Σ_i m_i g₀ᵀ O_{G_i}(q)  ⇒  g(q) = ∂V/∂q = −Σ_i m_i J_viᵀ g₀
    d/dt ∂L/∂q̇_k − ∂L/∂q_k = Σ_j a_kj q̈_j + Σ_ij c_ijk q̇_i q̇_j + g_k, with the Christoffel symbols
    c_ijk = ½ (∂a_kj/∂q_i + ∂a_ki/∂q_j − ∂a_ij/∂q_k)   (c_ijk = c_jik), and
    C_kj = Σ_i c_ijk q̇_i, so that C(q, q̇)·q̇ = Σ_ij c_ijk q̇_i q̇_j and Ȧ − 2C is skew-symmetric.
    Friction opposes the motion: the actuators supply + F_v q̇ + F_s sgn(q̇) (sgn(0) = 0: no stiction model).
    F_e = [f; m] is the course's: the wrench the tool exerts ON the environment (world axes, moment about
    O_{n+1}), the same F as the statics' τ = Jᵀ F_e (server.models.arm.differential.statics); the course's
    A q̈ + B = τ − Jᵀ F_e puts the actuators' share Jᵀ F_e on the side of τ, hence the + Jᵀ F_e term.

Notes on the printed course: V = gᵀ Σ O_{G_i} m_i has the wrong sign for a g₀ that points down; the
friction line's "− F_S sgn(q̇)" must be "+"; r_kj = Σ_i c_ijk q̇_i sums over i (not j).

Two computations of A(q): :func:`inertia_matrix_lesson` writes the course's sum out (Jacobians of
:func:`server.models.arm.differential.point_jacobian`); :func:`inertia_matrix` is pinocchio's CRBA (the
engine, :class:`DynamicEngine`, used everywhere else; pinocchio returns fresh arrays). ∂A/∂q is exact:
column j of A is the RNEA at q̇ = 0, q̈ = e_j, g₀ = 0, and pinocchio differentiates the RNEA analytically.
The module functions validate their input (ModelInputError naming the field) and call the engine.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
import pinocchio as pin

from server.models.arm.differential import statics
from server.models.arm.geometric import check_configuration, check_state, forward
from server.models.arm.trajectory_joint import Profile, joint_trajectory, sample_times
from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_CHRISTOFFEL_JOINTS, MAX_MAGNITUDE, MAX_SIMULATION_SAMPLES, MAX_SIMULATION_WORK
from server.models.engine import checked, jacobian_from_frames, pinocchio_model
from server.models.engine.pinocchio_model import build_model
from server.models.robot import Robot

#: Default gravity g₀ in the world frame, m/s².
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
CONTROL_KINDS = ("zero", "constant", "gravity", "pd", "computed_torque")
INTEGRATORS = ("rk4", "semi_implicit")
#: Bandwidth ω (rad/s) of the default controller gains (critically damped: K_p = ω², K_d = 2ω).
DEFAULT_BANDWIDTH = 10.0
#: A simulation stops (``diverged``) once |q| or |q̇| exceeds this (rad, m, rad/s, m/s).
DIVERGENCE_BOUND = 1e6
#: ... checked every DIVERGENCE_CHECK steps during the run (and on every sample after it).
DIVERGENCE_CHECK = 50


# --- input checks --------------------------------------------------------------------------------

def require_inertia(robot: Robot, field: str = "robot") -> None:
    """Refuse a robot whose links lack inertial parameters, naming them."""
    missing = robot.missing_inertia
    if missing:
        names = ", ".join(f"{robot.joints[i].name or f'q{i + 1}'} (joints[{i}])" for i in missing)
        raise ModelInputError(field, f"links without inertial parameters (mass, com, inertia): {names}")


_DEFAULT_G0 = np.array(DEFAULT_GRAVITY)
_DEFAULT_G0.flags.writeable = False
_FLOAT64 = np.dtype(np.float64)
_ndarray = np.ndarray
_within, _motion_check = checked.within, checked.motion_within_and_effort_finite


def gravity_vector3(gravity, field: str = "gravity") -> np.ndarray:
    """g₀ (3,), m/s², world axes (the default [0, 0, −9.81] when None)."""
    if gravity is None:
        return _DEFAULT_G0
    g0 = np.asarray(gravity, dtype=float).reshape(-1)
    if g0.shape != (3,) or not np.all(np.isfinite(g0)):
        raise ModelInputError(field, "gravity is 3 finite numbers [g_x, g_y, g_z] in m/s², world axes")
    return g0


# --- the lesson: the course's sums written out ------------------------------------------------------

def inertia_matrix_lesson(robot: Robot, q) -> np.ndarray:
    """A(q) = Σ_i m_i J_viᵀ J_vi + J_ωiᵀ I_i⁰ J_ωi (n, n); J_vi of G_i, I_i⁰ = R_{0,i} I_i R_{0,i}ᵀ."""
    require_inertia(robot)
    q = check_configuration(robot, q, "q")
    frames = forward(robot, q).frames
    A = np.zeros((robot.dof, robot.dof))
    for i, joint in enumerate(robot.joints):
        J = _com_jacobian(robot, frames, i)
        Jv, Jw = J[:3], J[3:]
        R = frames[i][:3, :3]
        A += joint.mass * Jv.T @ Jv + Jw.T @ (R @ joint.inertia @ R.T) @ Jw
    return A


def potential_energy_lesson(robot: Robot, q, gravity=None) -> float:
    """V(q) = −Σ_i m_i g₀ᵀ O_{G_i}(q), J (zero at the world origin)."""
    require_inertia(robot)
    q = check_configuration(robot, q, "q")
    g0 = gravity_vector3(gravity)
    frames = forward(robot, q).frames
    return float(-sum(j.mass * g0 @ (F[:3, :3] @ j.com + F[:3, 3]) for j, F in zip(robot.joints, frames)))


def gravity_torque_lesson(robot: Robot, q, gravity=None) -> np.ndarray:
    """g(q) = ∂V/∂q = −Σ_i m_i J_viᵀ g₀ (n,), N·m or N."""
    require_inertia(robot)
    q = check_configuration(robot, q, "q")
    g0 = gravity_vector3(gravity)
    frames = forward(robot, q).frames
    return -sum(j.mass * _com_jacobian(robot, frames, i)[:3].T @ g0 for i, j in enumerate(robot.joints))


def _com_jacobian(robot: Robot, frames: np.ndarray, i: int) -> np.ndarray:
    """[J_vi; J_ωi] (6, n) of the centre of mass G_i of body i + 1, from the frames world → R_k at q."""
    G = frames[i][:3, :3] @ robot.joints[i].com + frames[i][:3, 3]
    return jacobian_from_frames(robot.sigma, frames, G, i + 1)


# --- the engine: pinocchio -----------------------------------------------------------------------

class DynamicEngine:
    """pinocchio's algorithms on one robot, for repeated calls (simulation, control loops): inputs are
    trusted float arrays (n,) and g₀ (3,) — the module functions validate, then call these methods.

    By default the robot's shared model (``server.models.engine.pinocchio_model``, its ``lock`` held
    around every use of ``data``); ``private=True`` builds an own model (a long simulation then holds
    no shared lock). Each call sets the gravity g₀ it is given on the model, unless that very array was the
    last one set (g₀ is not copied: do not modify it in place)."""

    def __init__(self, robot: Robot, private: bool = False) -> None:
        require_inertia(robot)
        built = build_model(robot) if private else pinocchio_model(robot)
        self.model, self.data, self.lock = built.model, built.data, built.lock
        self.dof = robot.dof
        self.fv = np.array([j.fv for j in robot.joints])
        self.fs = np.array([j.fs for j in robot.joints])
        self.has_friction = bool(np.any(self.fv) or np.any(self.fs))
        self._g0: np.ndarray | None = None

    def _gravity(self, g0: np.ndarray) -> None:
        """Set g₀ on the model (call under ``lock``)."""
        if g0 is not self._g0:
            self.model.gravity.linear = g0
            self._g0 = g0

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """F_v q̇ + F_s sgn(q̇)."""
        return self.fv * qd + self.fs * np.sign(qd)

    def inverse(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, g0: np.ndarray,
                friction: bool = True) -> np.ndarray:
        """τ = A q̈ + C q̇ + g (RNEA) + friction."""
        with self.lock:
            if g0 is not self._g0:                     # (a method call less on the usual path)
                self._gravity(g0)
            tau = pin.rnea(self.model, self.data, q, qd, qdd)
        return tau + self.friction(qd) if friction and self.has_friction else tau

    def checked_inverse(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, friction: bool,
                        bound: float) -> np.ndarray | None:
        """τ at the default g₀ (:meth:`inverse`) when q, q̇, q̈ have n values each within ±``bound`` and τ is finite,
        all judged in one compiled pass after the RNEA (``checked.motion_within_and_effort_finite``: the RNEA costs
        about as much as checking each vector in Python, and computing on a refused input only wastes that work);
        None otherwise, and for a size pinocchio refuses or an argument that is not a float64 vector."""
        try:
            with self.lock:
                if _DEFAULT_G0 is not self._g0:
                    self._gravity(_DEFAULT_G0)
                tau = pin.rnea(self.model, self.data, q, qd, qdd)
            if friction and self.has_friction:
                tau = tau + self.friction(qd)
            return tau if _motion_check(q, qd, qdd, tau, self.dof, bound) else None
        except (ValueError, TypeError):
            return None

    def checked_inertia(self, q: np.ndarray, bound: float) -> np.ndarray | None:
        """A(q) (:meth:`inertia`) when q has n values within ±``bound`` (one compiled pass first), else None."""
        try:
            if not _within(q, self.dof, bound):
                return None
        except TypeError:                            # not a C-contiguous float64 vector: not the compiled signature
            return None
        with self.lock:
            return pin.crba(self.model, self.data, q)

    def forward(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, g0: np.ndarray,
                friction: bool = True) -> np.ndarray:
        """q̈ = A⁻¹(τ − C q̇ − g − friction) (ABA)."""
        effort = tau - self.friction(qd) if friction and self.has_friction else tau
        with self.lock:
            self._gravity(g0)
            return pin.aba(self.model, self.data, q, qd, effort)

    def inertia(self, q: np.ndarray) -> np.ndarray:
        """A(q) (CRBA; pinocchio 4's binding returns the full symmetric matrix)."""
        with self.lock:
            return pin.crba(self.model, self.data, q)

    def gravity(self, q: np.ndarray, g0: np.ndarray) -> np.ndarray:
        """g(q)."""
        with self.lock:
            self._gravity(g0)
            return pin.computeGeneralizedGravity(self.model, self.data, q)

    def energy(self, q: np.ndarray, qd: np.ndarray, g0: np.ndarray) -> tuple[float, float]:
        """(K, V) in J."""
        with self.lock:
            self._gravity(g0)
            return (float(pin.computeKineticEnergy(self.model, self.data, q, qd)),
                    float(pin.computePotentialEnergy(self.model, self.data, q)))

    def inertia_derivatives(self, q: np.ndarray) -> np.ndarray:
        """dA[i, j, k] = ∂a_ij/∂q_k: column j of A is the RNEA at q̇ = 0, q̈ = e_j, g₀ = 0."""
        n = q.shape[0]
        dA = np.empty((n, n, n))
        zero, unit = np.zeros(n), np.zeros(n)
        with self.lock:
            self._gravity(_NO_GRAVITY)
            for j in range(n):
                unit[:] = 0.0
                unit[j] = 1.0
                pin.computeRNEADerivatives(self.model, self.data, q, zero, unit)
                dA[:, j, :] = self.data.dtau_dq
        return dA


_NO_GRAVITY = np.zeros(3)
_NO_GRAVITY.flags.writeable = False


def dynamic_engine(robot: Robot) -> DynamicEngine:
    """The robot's cached engine; refuses (ModelInputError) a robot whose links lack inertial parameters."""
    engine_ = robot.kept("dynamic_engine")
    return engine_ if engine_ is not None else robot.memo("dynamic_engine", lambda: DynamicEngine(robot))


def inertia_matrix(robot: Robot, q) -> np.ndarray:
    """A(q) (n, n), kg·m² / kg, by pinocchio's composite rigid body algorithm.

    Examples:
        The planar RR robot of chapter 9 (Example 2; ``robots/planar_2r.yaml``: m_1 = 2 kg, m_2 = 1.5 kg,
        l_1 = 0.4 m, centres of mass at l_c1 = 0.2 m and l_c2 = 0.15 m, I_1 = 0.02712 and I_2 = 0.0115875 kg·m²
        about them): the Euler–Lagrange sum gives
        a_11 = I_1 + I_2 + m_1·l_c1² + m_2·(l_1² + l_c2² + 2·l_1·l_c2·c2), a_12 = I_2 + m_2·(l_c2² + l_1·l_c2·c2),
        a_22 = I_2 + m_2·l_c2²; at q_2 = 0, a_11 = 0.5724575 and a_12 = 0.1353375, at q_2 = π/2, a_11 = 0.3924575
        and a_12 = a_22 = 0.0453375:

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> np.round(inertia_matrix(robot, [0.0, 0.0]), 4) + 0.0
        array([[0.5725, 0.1353],
               [0.1353, 0.0453]])
        >>> np.round(inertia_matrix(robot, [0.0, np.pi / 2]), 4) + 0.0
        array([[0.3925, 0.0453],
               [0.0453, 0.0453]])
    """
    engine_ = robot.kept("dynamic_engine") or dynamic_engine(robot)
    if type(q) is _ndarray and q.dtype is _FLOAT64:
        A = engine_.checked_inertia(q, MAX_MAGNITUDE)   # q checked in one compiled pass
        if A is not None:
            return A
    return engine_.inertia(check_configuration(robot, q, "q"))   # names what is wrong, or converts a list


def inertia_derivatives(robot: Robot, q) -> np.ndarray:
    """dA (n, n, n) with dA[i, j, k] = ∂a_ij/∂q_k, exact (analytic derivatives of the RNEA)."""
    return dynamic_engine(robot).inertia_derivatives(check_configuration(robot, q, "q"))


def christoffel_from_derivatives(dA: np.ndarray) -> np.ndarray:
    """c (n, n, n), c[i, j, k] = c_ijk = ½ (∂a_kj/∂q_i + ∂a_ki/∂q_j − ∂a_ij/∂q_k),
    from dA[i, j, k] = ∂a_ij/∂q_k."""
    return 0.5 * (np.transpose(dA, (2, 1, 0)) + np.transpose(dA, (1, 2, 0)) - dA)


def christoffel(robot: Robot, q) -> np.ndarray:
    """The Christoffel symbols c_ijk(q) of A (n, n, n), at most MAX_CHRISTOFFEL_JOINTS joints."""
    if robot.dof > MAX_CHRISTOFFEL_JOINTS:
        raise ModelInputError("robot", f"the Christoffel symbols are served for at most {MAX_CHRISTOFFEL_JOINTS} "
                                       f"joints (n³ values); this robot has {robot.dof}")
    c = christoffel_from_derivatives(inertia_derivatives(robot, q))
    _check_finite(c, "c_ijk", "q")
    return c


def coriolis_from_christoffel(c: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C (n, n) with C_kj = Σ_i c_ijk q̇_i."""
    return np.einsum("ijk,i->kj", c, qd)


def coriolis_matrix(robot: Robot, q, qd) -> np.ndarray:
    """C(q, q̇) (n, n) from the Christoffel symbols: C(q, q̇)·q̇ gathers the centrifugal and Coriolis efforts."""
    qd = check_configuration(robot, qd, "qd")
    return coriolis_from_christoffel(christoffel(robot, q), qd)


def gravity_torque(robot: Robot, q, gravity=None) -> np.ndarray:
    """g(q) = ∂V/∂q (n,), N·m or N: the efforts that hold the robot still against gravity."""
    return dynamic_engine(robot).gravity(check_configuration(robot, q, "q"), gravity_vector3(gravity))


def friction_torque(robot: Robot, qd) -> np.ndarray:
    """F_v q̇ + F_s sgn(q̇) (n,): the efforts the actuators spend against friction (sgn(0) = 0)."""
    return dynamic_engine(robot).friction(check_configuration(robot, qd, "qd"))


def external_torque(robot: Robot, q, wrench) -> np.ndarray:
    """Jᵀ F_e (n,): the joint efforts with which the tool exerts the wrench F_e on the environment (the statics)."""
    return statics(robot, q, wrench)


def energy(robot: Robot, q, qd, gravity=None) -> tuple[float, float]:
    """(K, V) in J: K = ½ q̇ᵀ A q̇, V = −Σ m_i g₀ᵀ O_{G_i}."""
    return dynamic_engine(robot).energy(check_configuration(robot, q, "q"), check_configuration(robot, qd, "qd"),
                                        gravity_vector3(gravity))


@dataclass(frozen=True)
class DynamicTerms:
    """The terms of τ at (q, q̇, q̈), each (n,) in N·m or N, and the matrices A (n, n), C (n, n), g (n,)."""

    A: np.ndarray
    C: np.ndarray
    g: np.ndarray
    inertial: np.ndarray    # A(q)·q̈
    coriolis: np.ndarray    # C(q, q̇)·q̇
    friction: np.ndarray    # F_v q̇ + F_s sgn(q̇)
    external: np.ndarray    # Jᵀ F_e

    @property
    def tau(self) -> np.ndarray:
        return self.inertial + self.coriolis + self.g + self.friction + self.external


def dynamic_terms(robot: Robot, q, qd, qdd, gravity=None, friction: bool = True, wrench=None) -> DynamicTerms:
    """τ split into its inertial, centrifugal/Coriolis, gravity, friction and external-wrench parts.

    Examples:
        The planar RR robot of chapter 9 (see :func:`inertia_matrix`) in a vertical plane, g₀ = (0, −9.81, 0),
        at q = (0, π/2), q̇ = (1, 1) rad/s, q̈ = (1, 0) rad/s². With h = m_2·l_1·l_c2·s2 = 0.09:
        C = [[−h·q̇_2, −h·(q̇_1 + q̇_2)], [h·q̇_1, 0]], C·q̇ = (−h·(2·q̇_1·q̇_2 + q̇_2²), h·q̇_1²) = (−0.27, 0.09);
        g = ((m_1·l_c1 + m_2·l_1)·g·c1 + m_2·l_c2·g·c12, m_2·l_c2·g·c12) = (9.81, 0); A·q̈ = (a_11, a_12):

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> terms = dynamic_terms(robot, [0.0, np.pi / 2], [1.0, 1.0], [1.0, 0.0], gravity=[0.0, -9.81, 0.0])
        >>> np.round(terms.C, 4) + 0.0
        array([[-0.09, -0.18],
               [ 0.09,  0.  ]])
        >>> for part in (terms.inertial, terms.coriolis, terms.g, terms.tau):
        ...     print(np.round(part, 4) + 0.0)
        [0.3925 0.0453]
        [-0.27  0.09]
        [9.81 0.  ]
        [9.9325 0.1353]
    """
    q = check_configuration(robot, q, "q")
    qd = check_configuration(robot, qd, "qd")
    qdd = check_configuration(robot, qdd, "qdd")
    A = inertia_matrix(robot, q)
    C = coriolis_matrix(robot, q, qd)
    g = gravity_torque(robot, q, gravity)
    fr = friction_torque(robot, qd) if friction else np.zeros(robot.dof)
    ext = external_torque(robot, q, wrench) if wrench is not None else np.zeros(robot.dof)
    terms = DynamicTerms(A, C, g, A @ qdd, C @ qd, fr, ext)
    _check_finite(np.append(terms.tau, C), "τ")
    return terms


def _check_finite(values: np.ndarray, what: str, field: str = "") -> None:
    """Refuse inputs so large that ``what`` (its ``values``) overflows double precision (one NaN or ±inf
    makes the sum non-finite: one builtin sum over a short vector, one numpy call otherwise)."""
    if not math.isfinite(sum(values.tolist()) if values.ndim == 1 and values.size <= 64 else values.sum()):
        raise ModelInputError(field, f"{what} overflows double precision: the joint values or rates are too large")


def require_regular_inertia(robot: Robot, engine_: DynamicEngine, q: np.ndarray) -> None:
    """Refuse a configuration where A(q) is singular (some joint motion moves no mass or inertia, so q̈ is
    undefined), naming the massless links: λ_min(A) ≤ n·ε·λ_max(A). A joint with a_jj = 0 moves nothing;
    the last such joint j names its link (robot.joints[j].mass), else the robot (a joint combination)."""
    A = engine_.inertia(q)
    eig = np.linalg.eigvalsh(A)
    tol = robot.dof * np.finfo(float).eps * max(float(eig[-1]), 0.0)
    if eig[0] > tol:
        return
    idle = np.flatnonzero(np.diag(A) <= tol)
    if idle.size:
        j = int(idle[-1])
        names = ", ".join(f"q{i + 1}" for i in idle)
        links = f"link {j + 1}" if j == robot.dof - 1 else f"links {j + 1}…{robot.dof}"
        raise ModelInputError(f"robot.joints[{j}].mass", f"A(q) is singular: a motion of {names} moves no mass or "
                              f"inertia ({links} massless, or with its mass on the axis and no inertia about it); "
                              f"give link {j + 1} a mass and an inertia")
    raise ModelInputError("robot", "A(q) is singular at this q: a combination of the joint motions moves no mass "
                                   "or inertia (check the links' masses and inertias)")


def inverse_dynamics(robot: Robot, q, qd, qdd, gravity=None, friction: bool = True, wrench=None) -> np.ndarray:
    """τ (n,) for the motion (q, q̇, q̈): pinocchio's RNEA, + friction, + Jᵀ F_e.

    Examples:
        The planar RR robot of chapter 9 with the numbers of :func:`dynamic_terms`: τ = A·q̈ + C·q̇ + g
        = (0.3924575 − 0.27 + 9.81, 0.0453375 + 0.09) N·m:

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> tau = inverse_dynamics(robot, [0.0, np.pi / 2], [1.0, 1.0], [1.0, 0.0], gravity=[0.0, -9.81, 0.0])
        >>> np.round(tau, 4) + 0.0
        array([9.9325, 0.1353])
    """
    engine_ = robot.kept("dynamic_engine") or dynamic_engine(robot)
    if gravity is None and wrench is None and type(q) is _ndarray and type(qd) is _ndarray and type(qdd) is _ndarray:
        tau = engine_.checked_inverse(q, qd, qdd, friction, MAX_MAGNITUDE)   # inputs and τ in one compiled pass
        if tau is not None:
            return tau
    q, qd, qdd = check_state(robot, q, qd, qdd)      # one pass over the 3n values; names what is wrong
    tau = engine_.inverse(q, qd, qdd, gravity_vector3(gravity), friction)
    if wrench is not None:
        tau = tau + external_torque(robot, q, wrench)
    _check_finite(tau, "τ")
    return tau


def forward_dynamics(robot: Robot, q, qd, tau, gravity=None, friction: bool = True, wrench=None) -> np.ndarray:
    """q̈ = A⁻¹(τ − C q̇ − g − friction − Jᵀ F_e) (n,), by pinocchio's articulated body algorithm.

    Examples:
        The planar RR robot of chapter 9 at rest at q = (0, π/2), its plane horizontal (default g₀ along −z: g = 0),
        with τ = (1, 0) N·m: q̈ = A⁻¹·τ = (a_22, −a_12) / det A, and a_12 = a_22 makes it
        (1, −1) / (a_11 − a_12) = ±1 / 0.34712 rad/s²:

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> np.round(forward_dynamics(robot, [0.0, np.pi / 2], [0.0, 0.0], [1.0, 0.0]), 4) + 0.0
        array([ 2.8808, -2.8808])
    """
    engine_ = dynamic_engine(robot)
    q = check_configuration(robot, q, "q")
    tau = check_configuration(robot, tau, "tau")
    if wrench is not None:
        tau = tau - external_torque(robot, q, wrench)
    qd = check_configuration(robot, qd, "qd")
    require_regular_inertia(robot, engine_, q)
    qdd = engine_.forward(q, qd, tau, gravity_vector3(gravity), friction)
    _check_finite(qdd, "q̈")
    return qdd


# --- simulation ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Control:
    """A joint controller for :func:`simulate` (efforts held constant over each step, as a sampled controller).

    kind "zero": τ = 0 (the robot falls);  "constant": τ = ``tau``;  "gravity": τ = g(q);
    "pd": τ = K_p (q_ref − q) − K_d q̇ (+ g(q) if ``gravity_compensation``), gains in N·m/rad, N·m·s/rad
    (or N/m, N·s/m); by default K_p = ω² a_ii(q0), K_d = 2ω a_ii(q0) with ω = DEFAULT_BANDWIDTH;
    "computed_torque": τ = A(q)(q̈_r + K_d (q̇_r − q̇) + K_p (q_r − q)) + C q̇ + g(q) + friction, with
    (q_r, q̇_r, q̈_r) the minimum-time ``profile`` motion q0 → ``q_ref`` of the trajectory models under the
    robot's K_v, K_a; gains in s⁻², s⁻¹, by default ω², 2ω (a critically damped error).
    A gain is a scalar or one value per joint."""

    kind: str = "zero"
    tau: np.ndarray | None = None
    q_ref: np.ndarray | None = None
    kp: np.ndarray | float | None = None
    kd: np.ndarray | float | None = None
    profile: str = "quintic"
    gravity_compensation: bool = False


@dataclass(frozen=True)
class Simulation:
    """Samples t (m,) s; q, qd (m, n); tau (m, n) the controller's efforts; energy (m,) = K + V and
    kinetic (m,) = K and potential (m,) = V in J; q_ref (m, n) the reference of a computed-torque run (else None).
    ``diverged`` says the run stopped early (|q| or |q̇| over DIVERGENCE_BOUND), ``reason`` why; ``dt`` the
    integration step, ``output_dt`` the time between returned samples (a multiple of dt; the last sample is t_f),
    ``steps`` the integration steps done."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    q_ref: np.ndarray | None
    diverged: bool
    reason: str
    dt: float = 0.0
    output_dt: float = 0.0
    steps: int = 0


def _gains(robot: Robot, value, field: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(robot.dof, float(arr[0]))
    if arr.shape != (robot.dof,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ModelInputError(field, f"a gain is one number ≥ 0 or {robot.dof} of them")
    return arr


def _control_law(robot: Robot, engine_: DynamicEngine, control: Control, q0: np.ndarray, t: np.ndarray,
                 g0: np.ndarray, friction: bool):
    """(law(k, q, q̇) → τ at sample k, the reference q_r at the samples t or None)."""
    n, kind = robot.dof, control.kind
    if kind == "zero":
        zero = np.zeros(n)
        return (lambda k, q, v: zero), None
    if kind == "constant":
        tau = check_configuration(robot, control.tau if control.tau is not None else np.zeros(n), "control.tau")
        return (lambda k, q, v: tau), None
    if kind == "gravity":
        return (lambda k, q, v: engine_.gravity(q, g0)), None
    if kind not in CONTROL_KINDS:
        raise ModelInputError("control.kind", f"unknown controller {kind!r}; choose one of {', '.join(CONTROL_KINDS)}")
    w = DEFAULT_BANDWIDTH
    scale = np.diag(engine_.inertia(q0)) if kind == "pd" else np.ones(n)
    kp = _gains(robot, w * w * scale if control.kp is None else control.kp, "control.kp")
    kd = _gains(robot, 2.0 * w * scale if control.kd is None else control.kd, "control.kd")
    if control.q_ref is None:
        raise ModelInputError("control.q_ref", f"the {kind} controller needs a reference configuration q_ref")
    q_ref = check_configuration(robot, control.q_ref, "control.q_ref")
    if kind == "pd":
        if control.gravity_compensation:
            return (lambda k, q, v: kp * (q_ref - q) - kd * v + engine_.gravity(q, g0)), None
        return (lambda k, q, v: kp * (q_ref - q) - kd * v), None
    # joint_trajectory refuses (ModelInputError) a profile name outside PROFILES
    reference = joint_trajectory(q0, q_ref, robot.qd_max, robot.qdd_max, cast(Profile, control.profile))
    qr, qdr, qddr = reference.evaluate(t)
    return (lambda k, q, v: engine_.inverse(q, v, qddr[k] + kd * (qdr[k] - v) + kp * (qr[k] - q), g0, friction)), qr


def _output_stride(steps: int, dt: float, output_dt: float | None) -> int:
    """k: every k-th step is returned (and the last); ``output_dt`` a whole multiple of dt, or None: every step when
    the samples fit MAX_SIMULATION_SAMPLES, else the smallest k that fits."""
    fits = max(1, math.ceil(steps / (MAX_SIMULATION_SAMPLES - 1)))
    if output_dt is None:
        return fits
    require_positive(output_dt, "output_dt", "output_dt", "s")
    k = round(output_dt / dt)
    if k < 1 or abs(k * dt - output_dt) > 1e-9 * max(1.0, output_dt):
        raise ModelInputError("output_dt", f"output_dt = {output_dt:g} s is not a whole multiple of dt = {dt:g} s")
    if k < fits:
        raise ModelInputError("output_dt", f"output_dt = {output_dt:g} s returns more than {MAX_SIMULATION_SAMPLES} "
                              f"samples: use output_dt ≥ {fits * dt:.6g} s")
    return k


def simulate(robot: Robot, q0, qd0, duration: float, dt: float, control: Control | None = None, gravity=None,
             friction: bool = True, integrator: str = "rk4", output_dt: float | None = None) -> Simulation:
    """Integrate A q̈ + C q̇ + g + friction = τ from (q0, q̇0) over [0, duration] s with a fixed step dt
    ("rk4": classic Runge–Kutta, 4th order; "semi_implicit": Euler, q̇ then q, 1st order and 4× cheaper — not
    symplectic in (q, q̇) since A depends on q). The controller's τ is held over each step. Without torque and
    friction E = K + V is constant: RK4 drifts as O(dt⁴), semi-implicit as O(dt). The samples are returned every
    ``output_dt`` s (a whole multiple of dt; default every step, or the smallest multiple that fits
    MAX_SIMULATION_SAMPLES) and at t_f; the work, steps × 2n state values, is bounded by MAX_SIMULATION_WORK.
    The run uses its own pinocchio model, so it holds no lock shared with other requests."""
    require_inertia(robot)
    control = control or Control()
    q = check_configuration(robot, q0, "q0").copy()
    v = check_configuration(robot, qd0, "qd0").copy()
    g0 = gravity_vector3(gravity)
    require_positive(duration, "duration", "the duration", "s")
    if integrator not in INTEGRATORS:
        raise ModelInputError("integrator",
                              f"unknown integrator {integrator!r}; choose one of {', '.join(INTEGRATORS)}")
    require_positive(dt, "dt", "the time step", "s")
    n = robot.dof
    if duration / dt * 2 * n > MAX_SIMULATION_WORK:
        raise ModelInputError("dt", f"duration / dt = {duration / dt:.0f} steps of {2 * n} state values (q, q̇) "
                              f"exceeds the work bound of {MAX_SIMULATION_WORK} (at most "
                              f"{MAX_SIMULATION_WORK // (2 * n)} steps): raise dt or shorten the run")
    t = sample_times(duration, dt, "dt", MAX_SIMULATION_WORK // (2 * n) + 2)
    m = t.shape[0]
    stride = _output_stride(m - 1, dt, output_dt)
    kept = np.zeros(m, dtype=bool)
    kept[::stride] = True
    kept[-1] = True
    out_m = int(kept.sum())
    engine_ = DynamicEngine(robot, private=True)
    require_regular_inertia(robot, engine_, q)
    law, q_ref = _control_law(robot, engine_, control, q, t, g0, friction)
    forward = engine_.forward
    Q, V, TAU = np.empty((out_m, n)), np.empty((out_m, n)), np.empty((out_m, n))
    E, K, P = np.empty(out_m), np.empty(out_m), np.empty(out_m)
    rk4 = integrator == "rk4"
    j = 0
    with np.errstate(all="ignore"):
        for k in range(m):
            tau = law(k, q, v)
            if kept[k]:
                Q[j], V[j], TAU[j] = q, v, tau
                K[j], P[j] = engine_.energy(q, v, g0)
                E[j] = K[j] + P[j]
                j += 1
            if k == m - 1 or (k % DIVERGENCE_CHECK == 0 and not np.abs(v).max() < DIVERGENCE_BOUND):
                break
            h = t[k + 1] - t[k]
            if rk4:
                hh = 0.5 * h
                a1 = forward(q, v, tau, g0, friction)
                v2 = v + hh * a1
                a2 = forward(q + hh * v, v2, tau, g0, friction)
                v3 = v + hh * a2
                a3 = forward(q + hh * v2, v3, tau, g0, friction)
                v4 = v + h * a3
                a4 = forward(q + h * v3, v4, tau, g0, friction)
                q = q + h * v + (h * h / 6.0) * (a1 + a2 + a3)      # = q + h/6 (v + 2 v2 + 2 v3 + v4)
                v = v + (h / 6.0) * (a1 + a4 + 2.0 * (a2 + a3))
            else:
                v = v + h * forward(q, v, tau, g0, friction)
                q = q + h * v
    recorded, stopped_at = j, k
    bounded = (np.abs(Q[:recorded]) < DIVERGENCE_BOUND).all(axis=1) & (np.abs(V[:recorded]) < DIVERGENCE_BOUND).all(axis=1)
    bad = ~(bounded & np.isfinite(TAU[:recorded]).all(axis=1) & np.isfinite(E[:recorded]))
    last = int(np.argmax(bad)) if bad.any() else recorded
    diverged = last < out_m
    times = t[kept]
    if diverged:
        when = times[max(last - 1, 0)] if bad.any() else t[stopped_at]
        reason = (f"the motion diverged (|q| or |q̇| over {DIVERGENCE_BOUND:g}) after t = {when:.4g} s; "
                  "the samples stop there")
    else:
        reason = ""
    ref = None if q_ref is None else q_ref[kept][:last]
    return Simulation(times[:last], Q[:last], V[:last], TAU[:last], E[:last], K[:last], P[:last], ref, diverged,
                      reason, dt=float(dt), output_dt=float(stride * dt), steps=stopped_at)
