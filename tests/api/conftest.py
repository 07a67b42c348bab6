import pytest
from fastapi.testclient import TestClient

from server.api.app import create_app


@pytest.fixture(scope="session")
def client():
    with TestClient(create_app()) as c:
        yield c
