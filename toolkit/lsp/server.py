"""The language server: pygls wiring around ``analysis`` (diagnostics, hover, definition, fixes).

Documents are validated when opened or saved, and after a pause in typing (``DEBOUNCE_S``): each
change restarts the pause, so a burst of keystrokes costs one validation. Validation runs on one
worker thread, off the protocol's loop, and a result is published only if the document has not
changed meanwhile.
"""

from __future__ import annotations

import asyncio
import logging
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import BinaryIO

from lsprotocol import types
from pygls import uris
from pygls.lsp.server import LanguageServer
from pygls.workspace import ServerTextPosition, ServerTextRange, TextDocument

import toolkit.lsp.analysis as an  # the module, not the package: no import cycle

from .. import __version__
from ..errors import InputError, LocomoError, UsageError
from ..validate.config import Config

DEBOUNCE_S = 0.1
"""The pause in typing after which a changed document is validated (seconds)."""

SOURCE = "locomo"

MAX_MESSAGE_BYTES = 64 * 1024 * 1024
"""Largest message body a client may announce (``Content-Length``); a whole workspace's text is less."""
MAX_HEADER_BYTES = 64 * 1024
"""Longest header line read at once."""


@dataclass
class _State:
    """Per-server state: the latest analysis and the pending validation of each document."""

    analyses: dict[str, an.Analysis] = field(default_factory=dict)
    loaded: dict[str, an.Analysis] = field(default_factory=dict)
    """The latest analysis of each document whose text loaded (names to complete mid-edit)."""
    pending: dict[str, asyncio.Task[None]] = field(default_factory=dict)
    worker: ThreadPoolExecutor = field(default_factory=lambda: ThreadPoolExecutor(1, "locomo-validate"))


def _file_of(uri: str) -> tuple[str, bool]:
    """The file name findings are reported for, and whether it is a file on disk."""
    path = uris.to_fs_path(uri) if uri.startswith("file:") else None
    return (path, True) if path else (uri, False)


def _analyse(uri: str, text: str) -> an.Analysis | None:
    """The analysis of an animation set; None for other YAML (workflows, compose files), left alone."""
    file, on_disk = _file_of(uri)
    if not an.is_animset(text, file):
        return None
    return an.analyse(text, file, None if on_disk else Config())


def _range(doc: TextDocument, span: an.Span) -> types.Range:
    server = ServerTextRange(ServerTextPosition(span.line, span.column),
                             ServerTextPosition(span.end_line, span.end_column))
    return doc.range_to_client_units(server)


def diagnostics(doc: TextDocument, result: an.Analysis) -> list[types.Diagnostic]:
    """The analysis' findings as LSP diagnostics (code = rule id, severity, related places)."""
    out = []
    for f in result.findings:
        related = [types.DiagnosticRelatedInformation(
            types.Location(doc.uri, _range(doc, an.token_span(result.lines, line, column))), "mentioned here")
            for line, column in f.related]
        out.append(types.Diagnostic(range=_range(doc, an.finding_span(result, f)), message=f.message,
                                    severity=types.DiagnosticSeverity(an.severity_rank(f.severity)),
                                    code=f.rule, source=SOURCE, related_information=related or None))
    return out


def create_server() -> LanguageServer:
    """A locomo language server, not yet started (``server.start_io()`` serves stdin/stdout)."""
    server = LanguageServer("locomo", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Incremental)
    state = _State()

    async def current(uri: str) -> tuple[TextDocument, an.Analysis | None]:
        """The document and an analysis of exactly its current text (None: not an animation set);
        a text not analysed yet is analysed on the worker, after any validation already running."""
        doc = server.workspace.get_text_document(uri)
        known = state.analyses.get(uri)
        if known is None or known.text != doc.source:
            try:
                known = await asyncio.get_running_loop().run_in_executor(state.worker, _analyse, uri, doc.source)
            except LocomoError:  # a broken project configuration: the diagnostic at 1:1 says so
                known = None
            remember(uri, known)
        return doc, known

    def remember(uri: str, result: an.Analysis | None) -> None:
        if result is None:
            state.analyses.pop(uri, None)
            state.loaded.pop(uri, None)
            return
        state.analyses[uri] = result
        if isinstance(result.document.data, dict):
            state.loaded[uri] = result

    async def validate(uri: str, delay: float) -> None:
        if delay:
            await asyncio.sleep(delay)
        doc = server.workspace.get_text_document(uri)
        text, version = doc.source, doc.version
        try:
            result = await asyncio.get_running_loop().run_in_executor(state.worker, _analyse, uri, text)
        except LocomoError as exc:  # what `locomo validate` stops at (a broken pyproject.toml): shown at 1:1
            doc = server.workspace.get_text_document(uri)
            if doc.version == version and doc.source == text:
                remember(uri, None)
                server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(
                    uri=uri, version=version, diagnostics=[types.Diagnostic(
                        range=types.Range(types.Position(0, 0), types.Position(0, 0)), message=str(exc),
                        severity=types.DiagnosticSeverity.Error, source=SOURCE)]))
            return
        except Exception as exc:  # a bug in the validator: say so in the editor's log, keep serving
            server.window_log_message(types.LogMessageParams(
                types.MessageType.Error, f"locomo: internal error validating {uri}: {type(exc).__name__}: {exc} "
                "(please report it with the file)"))
            return
        doc = server.workspace.get_text_document(uri)
        if doc.version != version or doc.source != text:
            return  # changed meanwhile: the newer change's own validation publishes
        remember(uri, result)
        server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(
            uri=uri, version=version, diagnostics=diagnostics(doc, result) if result is not None else []))

    def schedule(uri: str, delay: float) -> None:
        old = state.pending.pop(uri, None)
        if old is not None:
            old.cancel()
        task = asyncio.ensure_future(validate(uri, delay))
        state.pending[uri] = task
        task.add_done_callback(lambda t: state.pending.pop(uri, None) if state.pending.get(uri) is t else None)

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(params: types.DidOpenTextDocumentParams) -> None:
        schedule(params.text_document.uri, 0.0)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(params: types.DidChangeTextDocumentParams) -> None:
        schedule(params.text_document.uri, DEBOUNCE_S)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(params: types.DidSaveTextDocumentParams) -> None:
        schedule(params.text_document.uri, 0.0)  # sources and project config may have changed on disk

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(params: types.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        task = state.pending.pop(uri, None)
        if task is not None:
            task.cancel()
        remember(uri, None)
        server.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    async def hover(params: types.HoverParams) -> types.Hover | None:
        doc, result = await current(params.text_document.uri)
        if result is None:
            return None
        pos = doc.position_from_client_units(params.position)
        found = an.hover(result, pos.line, pos.character)
        if found is None:
            return None
        text, span = found
        return types.Hover(types.MarkupContent(types.MarkupKind.Markdown, text), _range(doc, span))

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    async def definition(params: types.DefinitionParams) -> types.Location | None:
        doc, result = await current(params.text_document.uri)
        if result is None:
            return None
        pos = doc.position_from_client_units(params.position)
        span = an.definition(result, pos.line, pos.character)
        return None if span is None else types.Location(doc.uri, _range(doc, span))

    @server.feature(types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=[" ", "["]))
    async def completion(params: types.CompletionParams) -> types.CompletionList | None:
        uri = params.text_document.uri
        doc, result = await current(uri)
        if result is None:
            return None
        pos = doc.position_from_client_units(params.position)
        found = an.completion(result, pos.line, pos.character, state.loaded.get(uri))
        if found is None:
            return None
        kind, names, span = found
        where = _range(doc, span)
        return types.CompletionList(is_incomplete=False, items=[
            types.CompletionItem(label=name, kind=types.CompletionItemKind.Reference, detail=kind,
                                 text_edit=types.TextEdit(where, name)) for name in names])

    @server.feature(types.TEXT_DOCUMENT_CODE_ACTION,
                    types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix]))
    async def code_action(params: types.CodeActionParams) -> list[types.CodeAction]:
        doc, result = await current(params.text_document.uri)
        if result is None:
            return []
        r = doc.range_from_client_units(params.range)
        span = an.Span(r.start.line, r.start.character, r.end.line, r.end.character)
        actions = []
        for fix in an.fixes(result, span):
            edits = [types.TextEdit(_range(doc, e.span), e.new_text) for e in fix.edits]
            diag = diagnostics_for(doc, result, fix)
            actions.append(types.CodeAction(title=fix.title, kind=types.CodeActionKind.QuickFix,
                                            diagnostics=diag, is_preferred=fix.preferred,
                                            edit=types.WorkspaceEdit(changes={doc.uri: edits})))
        return actions

    def diagnostics_for(doc: TextDocument, result: an.Analysis, fix: an.Fix) -> list[types.Diagnostic]:
        f = fix.finding
        return [types.Diagnostic(range=_range(doc, an.finding_span(result, f)), message=f.message,
                                 severity=types.DiagnosticSeverity(an.severity_rank(f.severity)),
                                 code=f.rule, source=SOURCE)]

    @server.feature(types.SHUTDOWN)
    def shutdown(params: None) -> None:
        state.worker.shutdown(wait=False, cancel_futures=True)

    return server


class _NoTraceback(logging.Filter):
    """Protocol errors (a malformed message) are logged as one line: the editor's log is for people."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info and record.exc_info[1] is not None:
            record.msg = f"{record.getMessage()}: {type(record.exc_info[1]).__name__}: {record.exc_info[1]}"
            record.args = None
            record.exc_info = None
        elif "Traceback (most recent call last)" in record.getMessage():  # pygls formats some itself
            record.msg = record.getMessage().split("\n", 1)[0]
            record.args = None
        return True


class _BoundedInput:
    """The client's stream as pygls reads it, with the announced body length bounded: a
    ``Content-Length`` of 10**20 is refused (exit 2), not passed on to ``read`` (OverflowError) or
    honoured by allocating gigabytes."""

    def __init__(self, stream: BinaryIO) -> None:
        self._stream = stream

    def readline(self) -> bytes:
        return self._stream.readline(MAX_HEADER_BYTES)

    def read(self, n: int) -> bytes:
        if n > MAX_MESSAGE_BYTES:
            raise InputError(f"the client announced a message of {n} bytes (Content-Length), more than "
                             f"{MAX_MESSAGE_BYTES:,}; a broken client or not a language-server client")
        return self._stream.read(n)


def serve(debug: bool = False) -> None:
    """Serve the language server protocol on stdin and stdout until the client exits.

    Log lines go to stderr (editors show them in the server's log); with ``debug`` they are verbose
    and keep their tracebacks.
    """
    if sys.stdin is None or sys.stdout is None or getattr(sys.stdout, "closed", False):
        raise UsageError("standard input or output is closed: the language server talks to an editor "
                         "over both (start `locomo lsp` from the editor)")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("locomo lsp: %(levelname)s %(message)s"))
    if not debug:
        handler.addFilter(_NoTraceback())
    root = logging.getLogger()
    root.addHandler(handler)
    root.setLevel(logging.DEBUG if debug else logging.WARNING)
    # pygls closes the stream it writes to when the client exits; it gets its own handle on fd 1,
    # so that sys.stdout (flushed by the CLI at exit) stays open.
    with os.fdopen(os.dup(sys.stdout.fileno()), "wb") as out:
        create_server().start_io(_BoundedInput(sys.stdin.buffer), out)  # type: ignore[arg-type]
