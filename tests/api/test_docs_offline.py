"""/docs and /redoc work without internet: every asset their pages reference is served by the app itself, and
the pages name no other host (a classroom network often has no internet)."""
from __future__ import annotations

import re
from urllib.parse import urlsplit

import pytest

_REFERENCE = re.compile(r"""(?:src|href|url)\s*[=:]\s*['"]([^'"]+)['"]""")
#: Every absolute URL the page text holds, wherever it stands (a script's string as well as an attribute).
_ABSOLUTE = re.compile(r"""(?:https?:)?//[A-Za-z0-9.-]+""")


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_docs_page_loads_and_serves_every_asset(client, page):
    response = client.get(page)
    assert response.status_code == 200
    assert "text/html" in response.headers["content-type"]
    html = response.text
    references = [ref for ref in _REFERENCE.findall(html) if not ref.startswith("#")]
    assert any(ref.endswith(".js") for ref in references), references
    for ref in references:
        assert not urlsplit(ref).netloc, f"{page} references another host: {ref}"
        asset = client.get(ref)
        assert asset.status_code == 200, f"{page} references {ref}, answered {asset.status_code}"
        assert asset.content, ref


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_docs_page_names_no_other_host(client, page):
    html = client.get(page).text
    assert _ABSOLUTE.findall(html) == []


def test_swagger_ui_asks_no_online_validator(client):
    assert '"validatorUrl": null' in client.get("/docs").text
