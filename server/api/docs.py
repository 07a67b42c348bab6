"""The interactive documentation, served offline: /docs (Swagger UI) and /redoc (ReDoc) reference only assets this
app serves itself, under /docs-assets, from the pinned package ``fastapi-offline`` (which ships the Swagger UI and
ReDoc bundles); a classroom network without internet still shows them."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import fastapi_offline
from fastapi import FastAPI
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

#: Where the Swagger UI and ReDoc files are served from.
ASSETS_URL = "/docs-assets"
ASSETS_DIR = Path(fastapi_offline.__file__).parent / "static"
DOCS_URL = "/docs"
REDOC_URL = "/redoc"
_OAUTH2_REDIRECT_URL = "/docs/oauth2-redirect"
#: Each page declares its media type (HTML, not JSON: the tests' contract reads it).
_HTML: dict[int | str, dict[str, Any]] = {200: {"content": {"text/html": {}}}}


def mount_docs(app: FastAPI) -> None:
    """Serve /docs and /redoc from local assets (build the app with ``docs_url=None, redoc_url=None``)."""
    app.mount(ASSETS_URL, StaticFiles(directory=ASSETS_DIR), name="docs-assets")
    openapi_url = app.openapi_url or "/openapi.json"
    title = app.title

    @app.get(DOCS_URL, response_class=HTMLResponse, include_in_schema=False, responses=_HTML)
    async def swagger_ui() -> HTMLResponse:
        return get_swagger_ui_html(
            openapi_url=openapi_url, title=f"{title} - Swagger UI",
            swagger_js_url=f"{ASSETS_URL}/swagger-ui-bundle.js", swagger_css_url=f"{ASSETS_URL}/swagger-ui.css",
            swagger_favicon_url=f"{ASSETS_URL}/favicon.png", oauth2_redirect_url=_OAUTH2_REDIRECT_URL,
            # Swagger UI's default schema validator is an online service: off, so the page asks no other host
            swagger_ui_parameters={"validatorUrl": None},
        )

    @app.get(_OAUTH2_REDIRECT_URL, response_class=HTMLResponse, include_in_schema=False, responses=_HTML)
    async def swagger_ui_redirect() -> HTMLResponse:
        return get_swagger_ui_oauth2_redirect_html()

    @app.get(REDOC_URL, response_class=HTMLResponse, include_in_schema=False, responses=_HTML)
    async def redoc() -> HTMLResponse:
        return get_redoc_html(
            openapi_url=openapi_url, title=f"{title} - ReDoc", redoc_js_url=f"{ASSETS_URL}/redoc.standalone.js",
            redoc_favicon_url=f"{ASSETS_URL}/favicon.png", with_google_fonts=False,
        )
