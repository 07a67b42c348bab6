"""Workspace (ch. 1 §1.1.7): the reachable cloud of a point of the arm and its envelope figures."""
from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import RobotRef
from server.models.arm.workspace import DEFAULT_SAMPLES, workspace
from server.models.core.limits import (
    MAX_JOINTS,
    MAX_WORKSPACE_SAMPLES,
    WORKSPACE_OPTIMIZER_ITERATIONS,
    WORKSPACE_OPTIMIZER_STARTS,
    WORKSPACE_SECTION_BINS,
)

router = APIRouter(prefix="/v1", tags=["workspace"], route_class=OrjsonRoute)


class WorkspaceIn(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"robot": "tx2_60", "point": "wrist", "samples": 2000, "seed": 0, "section": True}]})
    robot: RobotRef
    point: Literal["tool", "wrist"] | Annotated[int, Field(ge=0, le=MAX_JOINTS + 1)] = Field(
        "tool", description="the point whose workspace is sampled: 'tool' (O_{n+1}), 'wrist' (the wrist centre O_5 "
                            "of a 6-joint arm whose axes 4, 5, 6 meet; a 422 for a robot without one) or a frame "
                            "index k = 0..n+1 (the origin O_k of R_k in the DHM frames)", examples=["wrist"])
    samples: int = Field(DEFAULT_SAMPLES, ge=1, le=MAX_WORKSPACE_SAMPLES,
                         description=f"configurations drawn uniformly within the joint limits, at most "
                                     f"{MAX_WORKSPACE_SAMPLES}; each envelope figure is then refined by "
                                     f"{WORKSPACE_OPTIMIZER_STARTS} bounded local optimisations (L-BFGS-B, at most "
                                     f"{WORKSPACE_OPTIMIZER_ITERATIONS} iterations each)")
    seed: int = Field(0, ge=0, le=2**63 - 1, description="seed of the sampler: the same seed gives the same cloud")
    section: bool = Field(False, description="also answer the vertical section through z_0 (`sections`)")


class ReachOut(BaseModel):
    max_radius: float = Field(description="largest distance from the axis z_0 of the first joint, m (the "
                                          "datasheet's R.M for the wrist centre)")
    min_radius: float = Field(description="smallest distance from z_0, m")
    max_height: float = Field(description="highest point along z_0, measured from O_0, m")
    min_height: float = Field(description="lowest point along z_0, measured from O_0, m")


class ExtremesOut(BaseModel):
    max_radius: list[float] = Field(description="a configuration q reaching max_radius, rad or m")
    min_radius: list[float] = Field(description="a configuration q reaching min_radius, rad or m")
    max_height: list[float] = Field(description="a configuration q reaching max_height, rad or m")
    min_height: list[float] = Field(description="a configuration q reaching min_height, rad or m")


class SectionOut(BaseModel):
    plane: str = Field(description='"radial": the half-plane through z_0, coordinates (ρ, h)')
    points: list[list[float]] = Field(description="each sample as [ρ, h]: distance from z_0 and height, m")
    outline: list[list[float]] = Field(description=f"a closed polygon [ρ, h] around the cloud: the outermost ρ of "
                                                   f"each of {WORKSPACE_SECTION_BINS} height bands going up, then "
                                                   "the innermost coming down, m")


class WorkspaceOut(BaseModel):
    model_config = ConfigDict(json_schema_extra={"examples": [{
        "point": "wrist", "frame": 5, "samples": 2, "seed": 0,
        "points": [[0.21, -0.35, 0.62], [-0.12, 0.4, 0.18]], "manipulability": [0.041, 0.018],
        "reach": {"max_radius": 0.6003, "min_radius": 0.02, "max_height": 0.975, "min_height": -0.1115},
        "extremes": {"max_radius": [0.0, 1.5708, 0.0, 0.0, 0.0, 0.0], "min_radius": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                     "max_height": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "min_height": [0.0, 2.2253, 0.9163, 0, 0, 0]},
        "sections": [{"plane": "radial", "points": [[0.408, 0.62], [0.417, 0.18]],
                      "outline": [[0.408, 0.62], [0.417, 0.18]]}]}]})
    point: str = Field(description='"tool", "wrist" or the frame index given')
    frame: int = Field(description="k: the point is the origin of R_k (n+1: the tool frame)")
    samples: int = Field(description="configurations drawn")
    seed: int = Field(description="the sampler's seed")
    points: list[list[float]] = Field(description="the point at each sample, [x, y, z] in world coordinates, m")
    manipulability: list[float] = Field(description="w = √det(J·Jᵀ) of the robot's default task at each sample "
                                                    "(as /v1/jacobian reports it), for colouring the cloud")
    reach: ReachOut = Field(description="the envelope in R_0, refined by optimisation within the joint limits")
    extremes: ExtremesOut = Field(description="the configuration reaching each figure of `reach`")
    sections: list[SectionOut] | None = Field(description="the section through z_0 when `section` is true, else null")


@router.post("/workspace", response_model=WorkspaceOut)
def sample_workspace(req: WorkspaceIn) -> NumpyJSONResponse:
    """The reachable positions of a point of the arm (ch. 1 §1.1.7) sampled within the joint limits, coloured
    by manipulability, and the envelope (radii from z_0, heights) found by bounded optimisation."""
    ws = workspace(resolve_robot(req.robot), req.point, req.samples, req.seed, req.section)
    return NumpyJSONResponse(out(WorkspaceOut, ws, reach=out(ReachOut, ws.reach), extremes=ws.extremes,
                                 sections=None if ws.sections is None else [out(SectionOut, s) for s in ws.sections]))
