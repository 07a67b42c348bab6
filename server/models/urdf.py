"""URDF ↔ DHM: load a URDF serial chain as a DHM robot, and export a DHM robot as a URDF.

Loading places the DHM frames on the URDF's joint axes at the zero configuration by the rules of
chapter 3: z_i on the axis of joint i (oriented as the URDF axis, so q is the same number), x_i on the
common perpendicular from L_i to L_{i+1} (its foot O_i on L_i), R_0 = R_1 at q = 0, and for R_n, O_n the
foot of the tool point on L_n with x_n towards it. The DHM parameters then follow from T_{i-1,i}(0).
The URDF root → R_0 becomes the base transform, R_n → tool link the tool transform, and each link's
meshes and inertial parameters are re-expressed in the frame R_i of the body that carries them.
"""
from __future__ import annotations

import io
import math
import sysconfig
from dataclasses import replace
from pathlib import Path
from typing import cast
from xml.etree import ElementTree
from xml.sax.saxutils import escape

import numpy as np
import yourdfpy

from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_JOINTS, MAX_MAGNITUDE, MAX_URDF_BYTES, MAX_URDF_ELEMENTS
from server.models.core.spatial import axis_angle_to_matrix, homogeneous, inverse_transform, transform_to_placement
from server.models.engine import dhm_transform
from server.models.robot import Joint, Robot, Visual, robot_from_dict

_ACTUATED = {"revolute": 0, "continuous": 0, "prismatic": 1}
_EPS = 1e-9
#: A URDF material colour: red, green, blue, alpha (yourdfpy reads the four numbers of ``rgba``).
_RGBA = tuple[float, float, float, float]


def resolve_package_path(uri: str, urdf_dir: Path | None = None) -> Path:
    """Resolve ``package://pkg/rest`` (installed ROS-style data such as example-robot-data), ``file://``
    and relative paths to a local file."""
    if uri.startswith("file://"):
        return Path(uri[len("file://"):])
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        roots = [Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"]
        if urdf_dir is not None:
            roots += [urdf_dir, *urdf_dir.parents]
        for root in roots:
            for candidate in (root / rest, root / rest.split("/", 1)[-1]):
                if candidate.exists():
                    return candidate
        return roots[0] / rest
    return (urdf_dir / uri) if urdf_dir is not None else Path(uri)


def robot_from_urdf_file(path: str | Path, tool_link: str | None = None) -> Robot:
    """Load a URDF file (meshes resolved relative to it)."""
    path = Path(path)
    return robot_from_urdf(path.read_text(), base_dir=path.parent, tool_link=tool_link)


def robot_from_urdf(text: str, base_dir: Path | None = None, tool_link: str | None = None) -> Robot:
    """A URDF document (its serial chain with the most actuated joints) → DHM Robot.

    Examples:
        The RRP robot of chapter 3 §4, its joints as the course writes them (links without their inertial and
        visual parts). R_0 = R_1 at q = 0, so the base carries the 0.129 m of the first origin and the DHM table
        keeps a_1 = 0.120 m, a_2 = 0.130 m; at q = (π/2, 0, −0.1) the tool point O_3 (link_3's origin) is at
        Rot(z, π/2)·(0.120 + 0.130, 0, 0) + (0, 0, 0.129 − 0.1) = (0, 0.25, 0.029):

        >>> text = '''<robot name="RRP">
        ...   <link name="base_link"/> <link name="link_1"/> <link name="link_2"/> <link name="link_3"/>
        ...   <joint name="link1_to_base" type="revolute">
        ...     <parent link="base_link"/> <child link="link_1"/>
        ...     <origin xyz="0 0 0.129" rpy="0 0 0"/> <axis xyz="0 0 1"/>
        ...     <limit effort="300" velocity="0.1" lower="-3.14" upper="3.14"/>
        ...   </joint>
        ...   <joint name="link2_to_link1" type="revolute">
        ...     <parent link="link_1"/> <child link="link_2"/>
        ...     <origin xyz="0.120 0 0" rpy="0 0 0"/> <axis xyz="0 0 1"/>
        ...     <limit effort="300" velocity="0.1" lower="-3.14" upper="3.14"/>
        ...   </joint>
        ...   <joint name="link3_to_link2" type="prismatic">
        ...     <parent link="link_2"/> <child link="link_3"/>
        ...     <origin xyz="0.130 0 0"/> <axis xyz="0 0 1"/>
        ...     <limit effort="300" velocity="0.1" lower="-0.150" upper="0"/>
        ...   </joint>
        ... </robot>'''
        >>> robot = robot_from_urdf(text)
        >>> robot.structure, robot.dhm[0].tolist(), robot.base[:3, 3].tolist(), robot.q_lower[2].item()
        ('RRP', [0.0, 0.12, 0.13], [0.0, 0.0, 0.129], -0.15)
        >>> from server.models.arm.geometric import tool_transform
        >>> np.round(tool_transform(robot, [math.pi / 2, 0.0, -0.1])[:3, 3], 4) + 0.0
        array([0.   , 0.25 , 0.029])
    """
    if len(text.encode()) > MAX_URDF_BYTES:
        raise ModelInputError("urdf", f"a URDF document is at most {MAX_URDF_BYTES} bytes")
    try:
        root = ElementTree.fromstring(text)
    except (ElementTree.ParseError, ValueError) as exc:
        raise ModelInputError("urdf", f"not well-formed XML: {str(exc)[:200]}") from exc
    if root.tag != "robot" or not root.get("name"):
        raise ModelInputError("urdf", "a URDF document is a <robot name=\"...\"> element")
    try:  # NaN or inf in an origin reach yourdfpy's own products before our checks (_tree) refuse them
        with np.errstate(invalid="ignore", over="ignore"):
            urdf = yourdfpy.URDF.load(io.BytesIO(text.encode()), load_meshes=False, build_scene_graph=False,
                                      build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as exc:  # yourdfpy raises many kinds of errors on bad XML
        raise ModelInputError("urdf", f"not a readable URDF document: {str(exc)[:200]}") from exc
    model = urdf.robot
    links = {link.name: link for link in model.links}
    root_link, children = _tree(model, links)
    roots = [root_link]
    chain = _longest_chain(roots[0], children)
    actuated = [j for j in chain if j.type in _ACTUATED]
    if not 1 <= len(actuated) <= MAX_JOINTS:
        raise ModelInputError("urdf", f"the chain must hold 1 to {MAX_JOINTS} actuated joints, found {len(actuated)}")

    # World poses of every link at q = 0.
    pose = {roots[0]: np.eye(4)}
    order = [roots[0]]
    for parent in order:
        for joint in children.get(parent, []):
            pose[joint.child] = pose[parent] @ _origin(joint)
            order.append(joint.child)

    tool_name = tool_link or _farthest_fixed_leaf(actuated[-1].child, children, pose)
    if tool_name not in pose:
        raise ModelInputError("tool_link", f"no link named {tool_name!r}")
    frames = _dhm_frames(actuated, pose, pose[tool_name][:3, 3])
    base = frames[0]
    joints = []
    for i, joint in enumerate(actuated):
        previous = frames[i - 1] if i > 0 else base
        joints.append(_dhm_row(joint, inverse_transform(previous) @ frames[i]))
    body_of = _bodies(roots[0], children, actuated)
    joints = [_with_inertia(joints[k], [links[name] for name, b in body_of.items() if b == k + 1],
                            frames[k], pose) for k in range(len(joints))]
    visuals = tuple(_visuals(links, body_of, [base, *frames], pose, base_dir))
    robot = Robot(name=model.name or "urdf", joints=tuple(joints), base=base,
                  tool=inverse_transform(frames[-1]) @ pose[tool_name], source="urdf",
                  description=f"URDF chain {_short(roots[0])} → {_short(tool_name)}", visuals=visuals)
    try:  # the checks an inline robot passes: finite and bounded numbers, PSD inertias, names
        robot_from_dict(robot.to_dict())
    except ModelInputError as exc:
        raise ModelInputError("urdf", f"converted to DHM, {exc.field}: {exc.reason}") from exc
    return robot


def _short(name: str) -> str:
    """A name as quoted in a message: at most 40 characters of it."""
    return name if len(name) <= 40 else name[:40] + "…"


def _tree(model, links: dict) -> tuple[str, dict[str, list]]:
    """(the root link, link name → the joints below it) of a URDF that is one tree of declared links with
    finite, bounded numbers; raises ModelInputError (a cycle, a second parent, an undeclared link, …)."""
    if len(links) > MAX_URDF_ELEMENTS or len(model.joints) > MAX_URDF_ELEMENTS:
        raise ModelInputError("urdf", f"a URDF document has at most {MAX_URDF_ELEMENTS} links and as many joints")
    children: dict[str, list] = {}
    parent_of: dict[str, str] = {}
    for joint in model.joints:
        name = _short(str(joint.name))
        if joint.type not in _ACTUATED and joint.type != "fixed":
            raise ModelInputError("urdf", f"joint {name!r} is {_short(str(joint.type))}: only revolute, continuous, "
                                  "prismatic and fixed joints make a serial chain")
        if joint.mimic is not None:
            raise ModelInputError("urdf", f"joint {name!r} mimics another joint: not a serial chain")
        for end in (joint.parent, joint.child):
            if end not in links:
                raise ModelInputError("urdf", f"joint {name!r} names the link {_short(str(end))!r}, "
                                      "which the document does not declare")
        if joint.child in parent_of:
            raise ModelInputError("urdf", f"link {_short(joint.child)!r} is the child of two joints: not a tree")
        parent_of[joint.child] = joint.parent
        _check_joint_numbers(joint, name)
        children.setdefault(joint.parent, []).append(joint)
    for link in links.values():
        _check_inertial(link)
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        raise ModelInputError("urdf", f"a URDF tree has one root link, found {len(roots)}")
    reached, stack = {roots[0]}, [roots[0]]
    while stack:
        for joint in children.get(stack.pop(), []):
            if joint.child in reached:
                raise ModelInputError("urdf", f"joint {_short(joint.name)!r} closes a loop: not a tree")
            reached.add(joint.child)
            stack.append(joint.child)
    if len(reached) != len(links):
        raise ModelInputError("urdf", "some links hang in a loop that the root does not reach: not a tree")
    return roots[0], children


def _finite(values, what: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)) or (arr.size and np.abs(arr).max() > MAX_MAGNITUDE):
        raise ModelInputError("urdf", f"{what}: the numbers must be finite and within ±{MAX_MAGNITUDE:g} (SI units)")
    return arr


def _check_joint_numbers(joint, name: str) -> None:
    if joint.origin is not None:
        _finite(joint.origin, f"joint {name!r}, origin")
    if joint.type in _ACTUATED:
        axis = _finite(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], f"joint {name!r}, axis")
        if axis.shape != (3,) or np.linalg.norm(axis) < 1e-9:
            raise ModelInputError("urdf", f"joint {name!r}: its axis must be a non-zero vector of 3 numbers")
    limit = joint.limit
    if limit is not None:
        values = [v for v in (limit.lower, limit.upper, limit.velocity, limit.effort) if v is not None]
        _finite(values, f"joint {name!r}, limit")


def _check_inertial(link) -> None:
    inertial = link.inertial
    if inertial is None:
        return
    what = f"link {_short(link.name)!r}, inertial"
    if inertial.mass is not None and _finite(inertial.mass, what) < 0:
        raise ModelInputError("urdf", f"{what}: the mass must be non-negative")
    for part in (inertial.origin, inertial.inertia):
        if part is not None:
            _finite(part, what)


def _origin(joint) -> np.ndarray:
    return np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)


def _longest_chain(root: str, children: dict[str, list]) -> list:
    """The root-to-leaf joint path with the most actuated joints (ties: the first in the file), in time
    linear in the size of the tree: the best count below each link, leaves first, then the best path down."""
    order, stack = [], [root]
    while stack:                                       # a tree (checked by _tree): each link once
        link = stack.pop()
        order.append(link)
        stack.extend(j.child for j in children.get(link, []))
    best_below: dict[str, int] = {}
    for link in reversed(order):
        best_below[link] = max((best_below[j.child] + (j.type in _ACTUATED) for j in children.get(link, [])),
                               default=0)
    path, link = [], root
    while children.get(link):
        joint = max(children[link], key=lambda j: best_below[j.child] + (j.type in _ACTUATED))  # first of ties
        path.append(joint)
        link = joint.child
    return path


def _farthest_fixed_leaf(start: str, children: dict[str, list], pose: dict) -> str:
    """Among the links rigidly attached to ``start``, the one farthest from it (the tool tip)."""
    attached, stack = [start], [start]
    while stack:
        for joint in children.get(stack.pop(), []):
            if joint.type == "fixed":
                attached.append(joint.child)
                stack.append(joint.child)
    return max(attached, key=lambda name: float(np.linalg.norm(pose[name][:3, 3] - pose[start][:3, 3])))


def _perpendicular(u: np.ndarray, hint: np.ndarray) -> np.ndarray:
    """A unit vector ⟂ u, as close as possible to ``hint``."""
    v = hint - (hint @ u) * u
    if np.linalg.norm(v) < 1e-6:
        v = np.eye(3)[int(np.argmin(np.abs(u)))]
        v = v - (v @ u) * u
    return v / np.linalg.norm(v)


def _dhm_frames(actuated: list, pose: dict, tool_point: np.ndarray) -> list[np.ndarray]:
    """The frames R_1..R_n (world, q = 0) placed by the DHM rules on the URDF joint axes."""
    axes = []
    for joint in actuated:
        F = pose[joint.child]  # child frame = joint frame at q = 0
        axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
        u = F[:3, :3] @ (axis / np.linalg.norm(axis))
        axes.append((F[:3, 3].copy(), u / np.linalg.norm(u)))
    n = len(axes)
    origins: list[np.ndarray] = []
    xs: list[np.ndarray] = []
    for i, (p, u) in enumerate(axes):
        previous = origins[-1] if origins else p
        if i == n - 1:
            o = p + ((tool_point - p) @ u) * u
            hint = tool_point - o if np.linalg.norm(tool_point - o) > 1e-6 else (xs[-1] if xs else np.array([1.0, 0, 0]))
            origins.append(o)
            xs.append(_perpendicular(u, hint))
            continue
        p2, u2 = axes[i + 1]
        w = np.cross(u, u2)
        if np.linalg.norm(w) > 1e-6:  # skew or intersecting axes: the unique common perpendicular
            d = p2 - p
            m = np.array([[u @ u, -(u @ u2)], [u @ u2, -(u2 @ u2)]])
            s, t = np.linalg.solve(m, [d @ u, d @ u2])
            o, foot = p + s * u, p2 + t * u2
            x = foot - o if np.linalg.norm(foot - o) > 1e-6 else w
        else:  # parallel axes: any perpendicular; take the one through the previous origin
            o = p + ((previous - p) @ u) * u
            d = (p2 - o) - ((p2 - o) @ u) * u
            x = d if np.linalg.norm(d) > 1e-6 else (xs[-1] if xs else np.array([1.0, 0, 0]))
        origins.append(o)
        xs.append(_perpendicular(u, x))
    return [homogeneous(np.column_stack([x, np.cross(u, x), u]), o) for (_, u), o, x in zip(axes, origins, xs)]


def _dhm_row(joint, M: np.ndarray) -> Joint:
    """Read (a, α, r, θ) off T_{i-1,i}(0) = M, and check the DHM form reproduces it."""
    alpha = math.atan2(-M[1, 2], M[2, 2])
    ca, sa = math.cos(alpha), math.sin(alpha)
    theta = math.atan2(ca * M[1, 0] + sa * M[2, 0], M[0, 0])
    a, r = M[0, 3], -sa * M[1, 3] + ca * M[2, 3]
    if np.abs(dhm_transform(a, alpha, r, theta) - M).max() > 1e-6:
        raise ModelInputError("urdf", f"joint {joint.name!r}: its frame cannot be written in DHM form")
    sigma = _ACTUATED[joint.type]
    limit = joint.limit
    bounded = joint.type != "continuous" and limit is not None and limit.lower is not None \
        and limit.upper is not None and limit.lower < limit.upper
    clean = [0.0 if abs(v) < 1e-12 else float(v) for v in (a, alpha, r, theta)]
    return Joint(sigma=sigma, a=clean[0], alpha=clean[1], r=clean[2], theta=clean[3],
                 q_min=float(limit.lower) if bounded else None, q_max=float(limit.upper) if bounded else None,
                 qd_max=float(limit.velocity) if limit is not None and limit.velocity else None,
                 name=joint.name)


def _bodies(root: str, children: dict[str, list], actuated: list) -> dict[str, int]:
    """Link name → body index (0 = base, k = after the k-th actuated joint) for the links of the chain
    and every link rigidly attached to them."""
    index = {j.name: k + 1 for k, j in enumerate(actuated)}
    body_of = {root: 0}
    stack = [root]
    while stack:
        link = stack.pop()
        for joint in children.get(link, []):
            if joint.type == "fixed":
                body_of[joint.child] = body_of[link]
            elif joint.name in index:
                body_of[joint.child] = index[joint.name]
            else:
                continue
            stack.append(joint.child)
    return body_of


def _with_inertia(joint: Joint, links: list, frame: np.ndarray, pose: dict) -> Joint:
    """Add the combined inertial parameters of the links of one body, expressed in R_i."""
    parts = []
    for link in links:
        inertial = link.inertial
        if inertial is None or inertial.mass is None:
            continue
        T = inverse_transform(frame) @ pose[link.name] @ (np.eye(4) if inertial.origin is None else inertial.origin)
        inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
        parts.append((float(inertial.mass), T[:3, 3], T[:3, :3] @ inertia @ T[:3, :3].T))
    if not parts:
        return joint
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass if mass > 0 else parts[0][1]
    inertia = sum(I + m * ((c - com) @ (c - com) * np.eye(3) - np.outer(c - com, c - com)) for m, c, I in parts)
    return replace(joint, mass=mass, com=com, inertia=(inertia + inertia.T) / 2)


def _visuals(links: dict, body_of: dict[str, int], frames: list[np.ndarray], pose: dict, base_dir: Path | None):
    for name, body in body_of.items():
        for visual in links[name].visuals:
            geometry = visual.geometry
            if geometry is None or geometry.mesh is None:
                continue
            path = resolve_package_path(geometry.mesh.filename, base_dir)
            if not path.exists():
                continue
            origin = np.eye(4) if visual.origin is None else visual.origin
            scale = geometry.mesh.scale
            scale = np.ones(3) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (3,)).copy()
            color = visual.material.color.rgba if visual.material is not None and visual.material.color is not None else None
            yield Visual(body=body, mesh=str(path), origin=inverse_transform(frames[body]) @ pose[name] @ origin,
                         scale=scale, rgba=None if color is None else cast(_RGBA, tuple(float(c) for c in color)))


# --- export ------------------------------------------------------------------------------------

def _xyz_rpy(T: np.ndarray) -> str:
    xyz, rpy = transform_to_placement(T)
    return f'xyz="{" ".join(f"{v:.12g}" for v in xyz)}" rpy="{" ".join(f"{v:.12g}" for v in rpy)}"'


def _align_z(direction: np.ndarray) -> np.ndarray:
    """A rotation taking z onto ``direction`` (for a cylinder drawn along a segment)."""
    d = direction / np.linalg.norm(direction)
    axis = np.cross([0.0, 0.0, 1.0], d)
    angle = math.atan2(np.linalg.norm(axis), d[2])
    return axis_angle_to_matrix([*axis, angle]) if np.linalg.norm(axis) > _EPS else \
        (np.eye(3) if d[2] > 0 else np.diag([1.0, -1.0, -1.0]))


def _link_xml(name: str, joint: Joint | None, segment: np.ndarray | None, radius: float) -> str:
    parts = [f'  <link name="{name}">']
    if joint is not None and joint.has_inertia:
        I, com = joint.inertia, joint.com
        assert I is not None and com is not None     # has_inertia: mass, com and inertia are all given
        parts += [
            "    <inertial>",
            f'      <origin xyz="{" ".join(f"{v:.12g}" for v in com)}" rpy="0 0 0"/>',
            f'      <mass value="{joint.mass:.12g}"/>',
            f'      <inertia ixx="{I[0, 0]:.12g}" ixy="{I[0, 1]:.12g}" ixz="{I[0, 2]:.12g}" '
            f'iyy="{I[1, 1]:.12g}" iyz="{I[1, 2]:.12g}" izz="{I[2, 2]:.12g}"/>',
            "    </inertial>",
        ]
    if joint is not None:
        shape = f'<box size="{2 * radius:.4g} {2 * radius:.4g} {4 * radius:.4g}"/>' if joint.is_prismatic \
            else f'<cylinder radius="{radius:.4g}" length="{4 * radius:.4g}"/>'
        parts += ["    <visual>", '      <origin xyz="0 0 0" rpy="0 0 0"/>', f"      <geometry>{shape}</geometry>",
                  '      <material name="joint"><color rgba="0.95 0.6 0.1 1"/></material>', "    </visual>"]
    if segment is not None and np.linalg.norm(segment) > 1e-6:
        T = homogeneous(_align_z(segment), segment / 2)
        parts += ["    <visual>", f"      <origin {_xyz_rpy(T)}/>",
                  f'      <geometry><cylinder radius="{radius / 2:.4g}" length="{np.linalg.norm(segment):.6g}"/></geometry>',
                  '      <material name="link"><color rgba="0.6 0.65 0.7 1"/></material>', "    </visual>"]
    parts.append("  </link>")
    return "\n".join(parts)


def robot_to_urdf(robot: Robot) -> str:
    """A URDF of the DHM robot: link_i carries R_i, joint_i has origin Rot(x,α)Trans(x,a)Rot(z,θ_i)Trans(z,r_i)
    at q = 0 and axis z; simple link geometry; the links' inertial parameters; a fixed base and tool."""
    radius = 0.02
    joints = robot.joints
    origins = [dhm_transform(j.a, j.alpha, j.r, j.theta) for j in joints]  # T_{i-1,i} at q = 0
    segments = [T[:3, 3] for T in origins[1:]] + [robot.tool[:3, 3]]
    lines = ['<?xml version="1.0"?>', f'<robot name="{escape(robot.name)}">', '  <link name="world"/>',
             _link_xml("base_link", None, None, radius)]
    lines.append(f'  <joint name="base_joint" type="fixed"><parent link="world"/><child link="base_link"/>'
                 f"<origin {_xyz_rpy(robot.base)}/></joint>")
    for i, (joint, origin, segment) in enumerate(zip(joints, origins, segments), start=1):
        lines.append(_link_xml(f"link_{i}", joint, segment, radius))
        kind = "prismatic" if joint.is_prismatic else "revolute"
        parent = "base_link" if i == 1 else f"link_{i - 1}"
        lower, upper = robot.q_lower[i - 1], robot.q_upper[i - 1]
        lines.append(
            f'  <joint name="{escape(joint.name or f"q{i}")}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="link_{i}"/><origin {_xyz_rpy(origin)}/>'
            f'<axis xyz="0 0 1"/><limit lower="{lower:.12g}" upper="{upper:.12g}" effort="100" '
            f'velocity="{robot.qd_max[i - 1]:.12g}"/>'
            f'<dynamics damping="{joint.fv:.12g}" friction="{joint.fs:.12g}"/></joint>')
    lines.append('  <link name="tool"/>')
    lines.append(f'  <joint name="tool_joint" type="fixed"><parent link="link_{len(joints)}"/><child link="tool"/>'
                 f"<origin {_xyz_rpy(robot.tool)}/></joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
