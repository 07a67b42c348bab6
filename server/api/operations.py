"""What /docs says of each operation beyond its schemas: a one-sentence summary, named whole-body request
examples, each a question the API answers with a 2xx (tests/api/test_examples.py posts every one), and the
errors it may answer that its router does not declare: the middlewares' 503 and 413, a 404 for an unknown id
(:func:`error_responses`; tests/api/test_openapi_errors.py holds real answers to them).

:func:`document` writes them onto the app's routes; a route missing here is an error at start-up, so that no
operation shows a function name for a title."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from fastapi.routing import APIRoute
from pydantic import TypeAdapter
from starlette.routing import BaseRoute

from server.api.admission import RETRY_AFTER_S, Family, default_families
from server.api.limits import MAX_BODY_BYTES

Example = dict[str, Any]
_Q = [0.3, -0.5]
#: An inline robot: the planar 2R of the course (l1 = 0.4 m, l2 = 0.3 m), as a DHM table with its tool.
PLANAR_2R_INLINE: dict[str, Any] = {
    "name": "my planar 2R",
    "joints": [{"sigma": 0, "a": 0.0, "alpha": 0.0, "r": 0.0, "theta": 0.0, "q_min": -3.14, "q_max": 3.14},
               {"sigma": 0, "a": 0.4, "alpha": 0.0, "r": 0.0, "theta": 0.0, "q_min": -3.14, "q_max": 3.14}],
    "tool": {"xyz": [0.3, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]},
}
#: The same planar 2R as a URDF document (lengths in metres, joints about z).
PLANAR_2R_URDF = """<?xml version="1.0"?>
<robot name="planar_2r_urdf">
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="tool"/>
  <joint name="q1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="3"/>
  </joint>
  <joint name="q2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="3"/>
  </joint>
  <joint name="tool" type="fixed">
    <parent link="link2"/><child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""


@dataclass(frozen=True)
class Operation:
    summary: str
    #: name → (one-line summary, request body); empty for an operation without a body
    examples: dict[str, tuple[str, Any]] = field(default_factory=dict)
    media_type: str = "application/json"


def _ex(**named: tuple[str, Any]) -> dict[str, tuple[str, Any]]:
    return named


OPERATIONS: dict[tuple[str, str], Operation] = {
    ("GET", "/health"): Operation("Check that the service answers, and its version."),
    ("GET", "/v1/robots"): Operation("List the preset robots of the course."),
    ("POST", "/v1/robots"): Operation("Save an inline robot under a new id.", _ex(
        planar_2r=("The course's planar 2R, as a DHM table", {"robot": PLANAR_2R_INLINE}),
        rp_arm=("A revolute then a prismatic joint, with a base offset", {"robot": {
            "name": "RP arm", "base": {"xyz": [0.0, 0.0, 0.5], "rpy": [0.0, 0.0, 0.0]},
            "joints": [{"sigma": 0, "q_min": -3.14, "q_max": 3.14},
                       {"sigma": 1, "alpha": -1.5708, "q_min": 0.0, "q_max": 0.5}]}}))),
    ("POST", "/v1/robots/urdf"): Operation("Upload a URDF serial chain and save it as a DHM robot.", _ex(
        planar_2r=("The planar 2R as a URDF document", PLANAR_2R_URDF)), media_type="application/xml"),
    ("DELETE", "/v1/robots/{robot_id}"): Operation("Delete a saved robot with its token."),
    ("GET", "/v1/robots/{robot_id}"): Operation("Read a robot's description (a preset or a saved one)."),
    ("GET", "/v1/robots/{robot_id}/urdf"): Operation("Export a robot as a URDF document."),
    ("POST", "/v1/fk"): Operation("Compute the forward geometric model (MGD) at one configuration.", _ex(
        planar_2r=("Planar 2R preset, X_r as roll-pitch-yaw", {"robot": "planar_2r", "q": _Q}),
        puma_quaternion=("Puma 560 at a bent posture, X_r as a quaternion",
                         {"robot": "puma560", "q": [0.0, -0.5, 0.5, 0.0, 0.3, 0.0], "orientation": "quaternion"}),
        inline=("An inline robot", {"robot": PLANAR_2R_INLINE, "q": [0.5, 0.5]}))),
    ("POST", "/v1/fk/batch"): Operation("Compute the tool pose for many configurations at once.", _ex(
        planar_2r=("Three configurations of the planar 2R",
                   {"robot": "planar_2r", "q": [[0.0, 0.0], [0.3, -0.5], [1.57, 1.57]]}))),
    ("POST", "/v1/rotations/convert"): Operation("Convert an orientation from one representation to another.", _ex(
        rpy_to_matrix=("Roll-pitch-yaw to a rotation matrix", {"from": "rpy", "value": [0.1, 0.2, 0.3], "to": "matrix"}),
        quaternion_to_euler=("A unit quaternion to Euler ZXZ angles",
                             {"from": "quaternion", "value": [0.9239, 0.0, 0.0, 0.3827], "to": "euler_zxz"}),
        axis_angle_to_bryant=("An axis and angle to Bryant angles",
                              {"from": "axis_angle", "value": [0.0, 0.0, 1.0, 0.5], "to": "bryant"}))),
    ("POST", "/v1/trajectories/joint"): Operation("Plan a joint-space trajectory between two configurations.", _ex(
        trapezoid=("Synchronised trapezoidal profiles within the planar 2R's K_v and K_a",
                   {"robot": "planar_2r", "q0": [0.0, 0.0], "qf": [1.0, -0.5]}),
        quintic_tf=("Quintic law with an imposed final time",
                    {"q0": [0.0, 0.0], "qf": [1.0, -0.5], "kv": 2.0, "ka": 5.0, "profile": "quintic", "tf": 2.0}),
        via_points=("Through a via point without stopping",
                    {"q0": [0.0, 0.0], "qf": [1.0, 0.0], "via": [[0.5, 0.5]], "kv": 2.0, "ka": 5.0}))),
    ("POST", "/v1/trajectories/cartesian"): Operation("Plan a straight-line Cartesian trajectory of the tool.", _ex(
        planar_2r=("A segment of the planar 2R's tool point, between two configurations",
                   {"robot": "planar_2r", "start": {"q": [0.3, 0.8]}, "goal": {"q": [0.8, 0.5]},
                    "vmax": 0.2, "amax": 1.0}),
        positions=("From a configuration to a tool point",
                   {"robot": "planar_2r", "start": {"q": [0.3, 0.8]}, "goal": {"position": [0.45, 0.3, 0.0]},
                    "vmax": 0.2, "amax": 1.0}))),
    ("POST", "/v1/jacobian"): Operation("Compute the Jacobian at a configuration, with its singular values.", _ex(
        planar_2r=("Geometric J of the planar 2R, world axes", {"robot": "planar_2r", "q": [0.3, 0.8]}),
        stretched=("The stretched planar 2R: a singular J", {"robot": "planar_2r", "q": [0.0, 0.0]}),
        analytic_tool=("Puma 560, analytic J_a in roll-pitch-yaw",
                       {"robot": "puma560", "q": [0.0, -0.5, 0.5, 0.0, 0.3, 0.0], "kind": "analytic"}))),
    ("POST", "/v1/ik"): Operation("Solve the inverse geometric model (MGI) for a target pose.", _ex(
        planar_2r_point=("Planar 2R: both elbow solutions for a tool point",
                         {"robot": "planar_2r", "target": {"position": [0.5, 0.2, 0.0]}, "task": "planar"}),
        puma_T=("Puma 560: every analytic solution for a frame T", {"robot": "puma560", "target": {"T": [
            [1.0, 0.0, 0.0, 0.45], [0.0, -1.0, 0.0, 0.15], [0.0, 0.0, -1.0, 0.2], [0.0, 0.0, 0.0, 1.0]]}}),
        numeric=("A numeric method from an initial guess",
                 {"robot": "planar_2r", "target": {"position": [0.5, 0.2, 0.0]}, "method": "dls", "q0": [0.3, 0.5],
                  "task": "planar"}))),
    ("POST", "/v1/jacobian/batch"): Operation("Compute the Jacobian at many configurations at once.", _ex(
        planar_2r=("J of the planar 2R at three configurations",
                   {"robot": "planar_2r", "q": [[0.0, 0.0], [0.3, -0.5], [1.57, 1.57]]}))),
    ("POST", "/v1/ik/batch"): Operation("Solve the inverse geometric model (MGI) for many target frames.", _ex(
        puma_two=("Puma 560: two frames, the closed-form solution nearest the home q", {"robot": "puma560", "targets": [
            [[1.0, 0.0, 0.0, 0.45], [0.0, -1.0, 0.0, 0.15], [0.0, 0.0, -1.0, 0.2], [0.0, 0.0, 0.0, 1.0]],
            [[1.0, 0.0, 0.0, 0.40], [0.0, -1.0, 0.0, 0.10], [0.0, 0.0, -1.0, 0.3], [0.0, 0.0, 0.0, 1.0]]]}),
        planar_numeric=("Planar 2R: tool points by damped least squares from one guess", {
            "robot": "planar_2r", "method": "dls", "task": "planar", "q0": [0.3, 0.5], "targets": [
                [[1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 0.2], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
                [[1.0, 0.0, 0.0, 0.3], [0.0, 1.0, 0.0, 0.4], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]]}))),
    ("POST", "/v1/mdi"): Operation("Solve the inverse differential model (MDI) for a tool velocity.", _ex(
        planar_2r=("Joint rates for a tool velocity of the planar 2R",
                   {"robot": "planar_2r", "q": [0.3, 0.8], "xdot": [0.1, 0.0]}),
        dls=("Damped least squares near the stretched posture",
             {"robot": "planar_2r", "q": [0.0, 0.05], "xdot": [0.1, 0.0], "method": "dls", "damping": 0.05}))),
    ("POST", "/v1/statics"): Operation("Compute the joint torques that balance a wrench at the tool (τ = Jᵀ F).", _ex(
        planar_2r_weight=("Planar 2R holding 10 N along −y at its tool",
                          {"robot": "planar_2r", "q": [0.3, 0.8], "wrench": [0.0, -10.0, 0.0, 0.0, 0.0, 0.0]}))),
    ("POST", "/v1/dynamics/inverse"): Operation("Compute the joint torques of a motion (inverse dynamics).", _ex(
        planar_2r=("Planar 2R moving, gravity along −z", {"robot": "planar_2r", "q": _Q, "qd": [1.0, 0.5],
                                                         "qdd": [0.0, 0.0]}),
        vertical_gravity=("Planar 2R in a vertical plane (gravity along −y) at rest",
                          {"robot": "planar_2r", "q": _Q, "qd": [0.0, 0.0], "qdd": [0.0, 0.0],
                           "gravity": [0.0, -9.81, 0.0]}))),
    ("POST", "/v1/dynamics/forward"): Operation("Compute the joint accelerations under given torques (forward dynamics).",
                                               _ex(planar_2r=("Planar 2R released from rest under gravity along −y", {
                                                   "robot": "planar_2r", "q": _Q, "qd": [0.0, 0.0], "tau": [0.0, 0.0],
                                                   "gravity": [0.0, -9.81, 0.0]}))),
    ("POST", "/v1/dynamics/christoffel"): Operation("Compute the Christoffel symbols c_ijk of A(q).", _ex(
        planar_2r=("Planar 2R", {"robot": "planar_2r", "q": _Q}))),
    ("POST", "/v1/dynamics/simulate"): Operation("Simulate the arm's motion under a controller.", _ex(
        falling=("Planar 2R falling in a vertical plane, no torque",
                 {"robot": "planar_2r", "q0": [0.5, 0.0], "qd0": [0.0, 0.0], "duration": 1.0, "dt": 0.001,
                  "gravity": [0.0, -9.81, 0.0], "control": {"kind": "zero"}}),
        pd=("A PD controller with gravity compensation to a set point",
            {"robot": "planar_2r", "q0": [0.0, 0.0], "qd0": [0.0, 0.0], "duration": 1.0, "dt": 0.001,
             "output_dt": 0.01, "gravity": [0.0, -9.81, 0.0],
             "control": {"kind": "pd", "q_ref": [0.5, -0.5], "gravity_compensation": True}}))),
    ("POST", "/v1/mobile/kinematics"): Operation("Compute a wheeled robot's velocity from its inputs.", _ex(
        unicycle_wheels=("Unicycle from its wheel speeds", {"model": "unicycle", "params": {"r": 0.05, "l": 0.2},
                                                            "state": [0.0, 0.0, 0.0],
                                                            "inputs": {"wheel_speeds": [10.0, 8.0]}}),
        car=("Car-like robot from v and φ̇", {"model": "car", "params": {"L": 0.3, "phi_max": 0.6},
                                            "state": [0.0, 0.0, 0.0, 0.2], "inputs": {"v": 1.0, "phi_dot": 0.1}}))),
    ("POST", "/v1/mobile/simulate"): Operation("Simulate a wheeled robot under inputs or a controller.", _ex(
        unicycle_inputs=("Unicycle with constant (v, ω)", {"model": "unicycle", "params": {"r": 0.05, "l": 0.2},
                                                          "x0": [0.0, 0.0, 0.0], "duration": 2.0,
                                                          "inputs": [[0.5, 0.3]]}),
        line_following=("Unicycle following the x axis", {
            "model": "unicycle", "params": {"r": 0.05, "l": 0.2}, "x0": [0.0, 0.5, 0.0], "duration": 5.0,
            "output_dt": 0.1, "controller": {"kind": "path_following", "reference": {
                "kind": "line", "point": [0.0, 0.0], "heading": 0.0}, "speed": 0.5}}))),
    ("POST", "/v1/mobile/controllability"): Operation("Check a wheeled robot's controllability (Lie brackets).", _ex(
        unicycle=("Unicycle, rank also at θ = 0.5", {"model": "unicycle", "state": {"theta": 0.5}}),
        car=("Car-like robot, rank also at θ = 0.5, φ = 0.2", {"model": "car", "state": {"theta": 0.5, "phi": 0.2}}),
        wheel=("One wheel rolling on the plane", {"model": "wheel"}))),
    ("POST", "/v1/mobile/wheels"): Operation("Compute each wheel's velocity of an omnidirectional base.", _ex(
        three_wheels=("Three wheels at 120°, moving along x while turning",
                      {"wheels": [[0.3, 0.0], [-0.15, 0.26], [-0.15, -0.26]], "theta": 0.0, "v": 0.5, "omega": 0.2,
                       "wheel_radius": 0.05}))),
    ("POST", "/v1/symbolic/fk"): Operation("Derive the forward geometric model symbolically.", _ex(
        planar_2r=("Planar 2R, numbers as exact values", {"robot": "planar_2r"}),
        planar_2r_lengths=("Planar 2R with its lengths a1 (= l1) and a2 (the tool's x, = l2) kept as symbols",
                           {"robot": "planar_2r", "symbols": ["a1", "a2"]}))),
    ("POST", "/v1/symbolic/jacobian"): Operation("Derive the Jacobian, its determinant and singularities symbolically.",
                                                 _ex(planar_2r_lengths=("Planar 2R with symbolic lengths a1, a2", {
                                                     "robot": "planar_2r", "symbols": ["a1", "a2"]}))),
    ("POST", "/v1/symbolic/dynamics"): Operation("Derive the dynamic model by Lagrange symbolically.", _ex(
        planar_2r=("Planar 2R with symbolic masses m1, m2 and gravity g",
                   {"robot": "planar_2r", "symbols": ["m1", "m2", "g"]}))),
    ("POST", "/v1/symbolic/paul"): Operation("Write Paul's equations of the inverse geometric model.", _ex(
        planar_2r=("Planar 2R, split p = 1", {"robot": "planar_2r", "p": 1}))),
    ("POST", "/v1/workspace"): Operation("Sample a robot's workspace and measure its envelope.", _ex(
        planar_2r=("Planar 2R, 500 samples", {"robot": "planar_2r", "samples": 500}),
        scara_section=("SCARA with its vertical section", {"robot": "scara", "samples": 500, "section": True}))),
    ("POST", "/v1/exercises"): Operation("Pose an exercise whose answer the models compute and keep hidden.", _ex(
        T_0n=("T_{0,n} of the planar 2R at a configuration",
              {"robot": "planar_2r", "kind": "T_0n", "q": [1.5708, 0.0], "title": "MGD du 2R plan"}),
        trajectory=("Minimum time of a trapezoidal profile",
                    {"robot": "planar_2r", "kind": "trajectory", "q0": [0.0, 0.0], "qf": [1.0, -0.5]}))),
    ("GET", "/v1/exercises/by-code/{code}"): Operation("Open an exercise by its short code."),
    ("GET", "/v1/exercises/{exercise_id}"): Operation("Read an exercise's question (without its answer)."),
    ("POST", "/v1/exercises/{exercise_id}/answers"): Operation("Check a student's answer and record it.", _ex(
        matrix=("An answer to the T_{0,n} exercise of POST /v1/exercises (planar 2R at q = (π/2, 0))",
                {"answer": [[0, -1, 0, 0], [1, 0, 0, 0.7], [0, 0, 1, 0], [0, 0, 0, 1]], "student": "Ada"}),
        anonymous=("The same answer, anonymous",
                   {"answer": [[0, -1, 0, 0], [1, 0, 0, 0.7], [0, 0, 1, 0], [0, 0, 0, 1]]}))),
    ("GET", "/v1/exercises/{exercise_id}/results"): Operation("Read the students' results (instructor only)."),
}


def _error_body(detail: str) -> dict[str, Any]:
    """The body of every error but a 422: ``{"detail": "<what went wrong>"}``, as the middlewares and
    ``HTTPException`` write it."""
    return {"application/json": {"schema": {
        "type": "object", "required": ["detail"], "additionalProperties": False,
        "properties": {"detail": {"type": "string", "description": detail}}}}}


#: The Retry-After header of a 503 (admission) answer.
RETRY_AFTER_HEADER: dict[str, Any] = {
    "description": "seconds to wait before asking again", "required": True,
    "schema": {"type": "integer", "minimum": 0}, "example": RETRY_AFTER_S}
#: The 404 of an operation looking up its path parameter, by the parameter's name.
_NOT_FOUND = {"robot_id": "no preset nor saved robot has this id (GET /v1/robots lists the presets)",
              "exercise_id": "no exercise has this id", "code": "no exercise has this code"}
_VALIDATION_ERROR = {"description": "Validation Error", "content": {"application/json": {
    "schema": {"$ref": "#/components/schemas/HTTPValidationError"}}}}


def _has_body(route: APIRoute) -> bool:
    return route.body_field is not None or "requestBody" in (route.openapi_extra or {})


def _takes_robot_id(route: APIRoute) -> bool:
    """A ``robot`` of the request may be an id (a preset's or a saved robot's), so an unknown one is a 404: the
    body's ``robot`` admits a string (a body FastAPI reads, or one the route reads itself and declares in
    ``openapi_extra``), or a query parameter is named ``robot``."""
    if any(param.name == "robot" for param in route.dependant.query_params):
        return True
    schemas = []
    if route.body_field is not None:
        schemas.append(TypeAdapter(route.body_field.field_info.annotation).json_schema())
    content = (route.openapi_extra or {}).get("requestBody", {}).get("content", {})
    schemas += [media["schema"] for media in content.values() if isinstance(media.get("schema"), dict)]
    return any(_admits_string(schema.get("properties", {}).get("robot"), schema.get("$defs", {}))
               for schema in schemas)


def _admits_string(node: dict[str, Any] | None, defs: dict[str, Any]) -> bool:
    if node is None:
        return False
    if "$ref" in node:              # a ref into the document's components (not resolved here) is a model: no id
        name = node["$ref"].rsplit("/", 1)[-1]
        return name in defs and _admits_string(defs[name], defs)
    return node.get("type") == "string" or any(_admits_string(b, defs)
                                               for b in node.get("anyOf", []) + node.get("oneOf", []))


def error_responses(route: APIRoute, families: Sequence[Family]) -> dict[int | str, dict[str, Any]]:
    """The route's ``responses`` with the errors it answers that it does not declare itself:

    - 503 with ``Retry-After`` on an operation of an admission family (server/api/admission.py), when that family
      already runs its limit of requests;
    - 413 on an operation with a body, over :data:`MAX_BODY_BYTES` (server/api/limits.py), besides any bound of
      its own it declares;
    - 404 where a ``robot`` id or a path parameter names nothing, 422 where a body read by the route itself is
      refused;
    - a ``{"detail": …}`` body for every error the route declares without one (a 422 has FastAPI's own).

    Idempotent: the routers' routes are module-level, documented again by every ``create_app()``.
    """
    responses: dict[int | str, dict[str, Any]] = {
        code: dict(entry) for code, entry in (route.responses or {}).items()}
    declared = {str(code) for code in responses}
    family = next((f for f in families if f.serves(route.path)), None)
    if family is not None and "503" not in declared:
        responses[503] = {
            "description": f"the server already runs {family.limit} requests of the {family.name} family "
                           "(the most it runs at once): none of this one's work is done; ask again after "
                           "Retry-After seconds",
            "headers": {"Retry-After": RETRY_AFTER_HEADER},
            "content": _error_body("that the server is busy, and for how long to wait")}
    if _has_body(route):
        body_bound = f"the request body is over {MAX_BODY_BYTES} bytes (refused before it is read)"
        code_413 = next((code for code in responses if str(code) == "413"), None)
        if code_413 is None:
            responses[413] = {"description": body_bound}
        elif body_bound not in responses[code_413].get("description", ""):   # documented once per create_app()
            responses[code_413]["description"] = f"{responses[code_413].get('description', '')}; or {body_bound}"
        if "422" not in declared:
            responses[422] = dict(_VALIDATION_ERROR)
    if "404" not in declared:
        params = [p.name for p in route.dependant.path_params]
        if _takes_robot_id(route):
            responses[404] = {"description": "`robot` is an id that names no preset nor saved robot "
                                             "(GET /v1/robots lists the presets)"}
        elif params:
            responses[404] = {"description": "; ".join(_NOT_FOUND.get(p, f"nothing has this {p}") for p in params)}
    for code, entry in responses.items():
        if str(code)[0] in "45" and str(code) != "422" and "content" not in entry and "model" not in entry:
            entry["content"] = _error_body(entry.get("description") or "what went wrong")
    return responses


def document(routes: Sequence[BaseRoute]) -> None:
    """Write each operation's summary, named examples and undeclared error answers (:func:`error_responses`)
    onto its route (KeyError for an undocumented one); run on a router's routes before the app includes it (the
    paths are then the full ones: no prefix is added)."""
    families = default_families()
    for route in routes:
        if not isinstance(route, APIRoute) or not route.include_in_schema:
            continue
        route.responses = error_responses(route, families)
        for method in route.methods or ():
            operation = OPERATIONS[(method, route.path)]
            route.summary = operation.summary
            if operation.examples:
                examples = {name: {"summary": summary, "value": value}
                            for name, (summary, value) in operation.examples.items()}
                extra: dict[str, Any] = dict(route.openapi_extra or {})
                body = dict(extra.get("requestBody", {}))
                content = dict(body.get("content", {}))
                content[operation.media_type] = {**content.get(operation.media_type, {}), "examples": examples}
                extra["requestBody"] = {**body, "content": content}
                route.openapi_extra = extra
