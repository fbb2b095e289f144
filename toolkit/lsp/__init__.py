"""The validator as a language server: findings while typing, clip hover and definition, quick fixes.

``analysis`` holds what the server knows about a text, with no protocol in it; ``server`` wires it
to pygls. ``locomo lsp`` (or ``serve()``) speaks the language server protocol on stdin and stdout.
"""

from __future__ import annotations

from .analysis import Analysis, Edit, Fix, Span, analyse, definition, fixes, hover


def serve(debug: bool = False) -> None:
    """Serve the language server protocol on stdin and stdout (imports pygls only when called)."""
    from .server import serve as _serve

    _serve(debug)


__all__ = ["Analysis", "Edit", "Fix", "Span", "analyse", "definition", "fixes", "hover", "serve"]
