"""The API's routers, one per model family. Each module exposes ``router`` (a FastAPI APIRouter)."""
from server.api.routers import fk, robots, rotations
from server.api.routers import trajectory
from server.api.routers import differential
from server.api.routers import dynamics
from server.api.routers import mobile
from server.api.routers import symbolic

ROUTERS = [robots.router, fk.router, rotations.router, trajectory.router, differential.router, dynamics.router, mobile.router, symbolic.router]
