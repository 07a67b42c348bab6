"""Every test runs against its own data directory: saved robots never reach the user's real store."""
import os
import tempfile

os.environ["ROBOLAB_DATA"] = tempfile.mkdtemp(prefix="robolab-test-data-")
os.environ.pop("ROBOLAB_DATABASE_URL", None)
