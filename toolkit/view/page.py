"""One self-contained HTML page from a view document: the data as JSON, the viewer's JS and CSS inline.

Nothing is fetched (no network, no other file), so a page works when opened from ``file://``, mailed
or attached to a CI run. The viewer itself lives in ``assets/viewer.js`` and ``assets/viewer.css``.
"""

from __future__ import annotations

import html
import json
import os
from importlib import resources
from typing import Any

from ..io import write_text_atomic
from .document import VERSION


def _asset(name: str) -> str:
    return resources.files("toolkit.view").joinpath("assets").joinpath(name).read_text(encoding="utf-8")


def _json_for_script(doc: Any) -> str:
    """JSON that cannot end its <script> element early: '<', '>' and '&' become \\u escapes."""
    text = json.dumps(doc, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026") \
        .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def render_page(doc: dict[str, Any]) -> str:
    """The page's HTML for a document from ``toolkit.view.document``."""
    if doc.get("version") != VERSION:
        raise ValueError(f"view document version {doc.get('version')!r}; this viewer reads version {VERSION}")
    if doc.get("kind") not in ("plan", "simulation", "crowd", "evaluate"):
        raise ValueError(f"view document kind {doc.get('kind')!r} is not plan, simulation, crowd or evaluate")
    title = html.escape(str(doc.get("title", "locomo")))
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        "<link rel=\"icon\" href=\"data:,\">\n"
        f"<title>{title} — locomo</title>\n<style>\n{_asset('viewer.css')}</style>\n</head>\n<body>\n"
        "<noscript>This page needs JavaScript to draw the plan.</noscript>\n"
        f"<script id=\"locomo-data\" type=\"application/json\">{_json_for_script(doc)}</script>\n"
        f"<script>\n{_asset('viewer.js')}</script>\n</body>\n</html>\n"
    )


def write_page(out: str | os.PathLike[str], doc: dict[str, Any]) -> int:
    """Write the page atomically; returns its size in bytes."""
    text = render_page(doc)
    write_text_atomic(out, text)
    return len(text.encode("utf-8"))
