"""Every test runs against its own data directory: saved robots never reach the user's real store."""
import os
import tempfile

os.environ["ROBOLAB_DATA"] = tempfile.mkdtemp(prefix="robolab-test-data-")
os.environ.pop("ROBOLAB_DATABASE_URL", None)
# each TestClient start would load the compiled kernels again (~4 s); the tests compile them on first use
# instead, and tests/api/test_warmup.py checks the start-up hook itself
os.environ.setdefault("ROBOLAB_SKIP_WARMUP", "1")
