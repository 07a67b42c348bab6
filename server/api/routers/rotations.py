"""Orientation representations (chapter 2): convert between any two."""
from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field, field_validator

from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import FiniteFloat, Representation
from server.models.core.spatial import convert

router = APIRouter(prefix="/v1/rotations", tags=["rotations"], route_class=OrjsonRoute)


class ConvertRequest(BaseModel):
    model_config = ConfigDict(populate_by_name=True, extra="forbid")
    from_: Representation = Field(alias="from", description="representation of `value`")
    value: list[FiniteFloat] | list[list[FiniteFloat]] = Field(
        description="bryant [λ, μ, ν]; euler_zxz [ψ, θ, φ]; rpy [roll, pitch, yaw]; axis_angle [r_x, r_y, r_z, θ]; "
                    "quaternion [η, ε_x, ε_y, ε_z]; partial_cosines [x_n; z_n]; matrix 3×3 rows (rad)",
        examples=[[0.1, 0.2, 0.3]])
    to: Representation = Field(description="representation of the answer")

    @field_validator("value")
    @classmethod
    def _rows_of_one_length(cls, value: list[float] | list[list[float]]) -> list[float] | list[list[float]]:
        # a ragged list of rows is no matrix: said here, before numpy is asked to make an array of it
        if value and isinstance(value[0], list) and len({len(row) for row in value}) > 1:
            raise ValueError("the rows of a matrix value must all have the same length")
        return value


class ConvertResponse(BaseModel):
    value: list[float] | list[list[float]] = Field(description="the orientation in the `to` representation (a 3×3 list for matrix)")
    singular: bool = Field(description="true at a singularity of the target representation")
    note: str = Field(description="what was chosen at a singular case, or how the value was computed")


@router.post("/convert", response_model=ConvertResponse)
async def convert_rotation(req: ConvertRequest) -> NumpyJSONResponse:
    """Convert an orientation; singular cases (Bryant t13 = ±1, Euler t33 = ±1, axis-angle θ = 0 or π) are reported."""
    return NumpyJSONResponse(out(ConvertResponse, convert(req.from_, req.value, req.to)))
