"""The API's routers, one per model family. Each module exposes ``router`` (a FastAPI APIRouter)."""
from server.api.routers import (
           differential,
           dynamics,
           exercises,
           fk,
           mobile,
           robots,
           rotations,
           symbolic,
           trajectory,
           workspace,
)

ROUTERS = [robots.router, fk.router, rotations.router, trajectory.router, differential.router, dynamics.router, mobile.router, symbolic.router,
           workspace.router, exercises.router]
