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

#: In the order a request's path is matched: the cheap models most asked first (a grader's loop of /v1/fk).
ROUTERS = [fk.router, differential.router, rotations.router, dynamics.router, robots.router, trajectory.router,
           mobile.router, symbolic.router, workspace.router, exercises.router]
