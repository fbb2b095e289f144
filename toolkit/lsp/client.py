"""A small synchronous language-server client over stdio, for the tests, the benchmark and scripts.

It launches the server as a subprocess (``python cli.py lsp`` or ``locomo lsp``), frames JSON-RPC
messages with ``Content-Length`` headers as every editor does, and keeps what the server sends: the
answers to requests and the notifications (``textDocument/publishDiagnostics``) in arrival order.
"""

from __future__ import annotations

import json
import queue
import subprocess
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any


class LspError(RuntimeError):
    """The server answered a request with an error, or did not answer in time."""


class StdioClient:
    """``with StdioClient([...]) as c: c.initialize(root); c.open(uri, text); c.diagnostics(uri)``."""

    def __init__(self, command: Sequence[str], cwd: str | Path | None = None) -> None:
        self.process = subprocess.Popen(list(command), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, cwd=cwd)
        self._next_id = 0
        self._answers: dict[int, dict[str, Any]] = {}
        self._answered = threading.Condition()
        self.notifications: queue.Queue[tuple[float, dict[str, Any]]] = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.versions: dict[str, int] = {}
        self.stderr = ""
        """What the server wrote to stderr (its log), read when it has exited."""

    # --- framing ---------------------------------------------------------------------------

    def _send(self, message: dict[str, Any]) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        stdin: IO[bytes] | None = self.process.stdin
        assert stdin is not None
        stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        stdin.flush()

    def _read(self) -> None:
        out = self.process.stdout
        assert out is not None
        while True:
            length = None
            while True:
                line = out.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                name, _, value = line.decode("ascii").partition(":")
                if name.lower() == "content-length":
                    length = int(value)
            if length is None:
                continue
            message = json.loads(out.read(length))
            if "id" in message and "method" not in message:
                with self._answered:
                    self._answers[message["id"]] = message
                    self._answered.notify_all()
            elif "id" in message:  # a request from the server (e.g. workDoneProgress/create)
                self._send({"id": message["id"], "result": None})
            else:
                self.notifications.put((time.perf_counter(), message))

    def request(self, method: str, params: Any, timeout: float = 20.0) -> Any:
        self._next_id += 1
        rid = self._next_id
        self._send({"id": rid, "method": method, "params": params})
        deadline = time.monotonic() + timeout
        with self._answered:
            while rid not in self._answers:
                left = deadline - time.monotonic()
                if left <= 0 or self.process.poll() is not None:
                    raise LspError(f"no answer to {method} within {timeout} s")
                self._answered.wait(min(left, 0.2))
            answer = self._answers.pop(rid)
        if "error" in answer:
            raise LspError(f"{method}: {answer['error']}")
        return answer.get("result")

    def notify(self, method: str, params: Any) -> None:
        self._send({"method": method, "params": params})

    # --- the calls an editor makes -----------------------------------------------------------

    def initialize(self, root: str | Path) -> dict[str, Any]:
        root_uri = Path(root).resolve().as_uri()
        result = self.request("initialize", {"processId": None, "rootUri": root_uri, "capabilities": {
            "textDocument": {"publishDiagnostics": {"relatedInformation": True, "versionSupport": True},
                             "hover": {"contentFormat": ["markdown", "plaintext"]},
                             "codeAction": {"codeActionLiteralSupport": {
                                 "codeActionKind": {"valueSet": ["quickfix"]}}}}}})
        self.notify("initialized", {})
        return dict(result)

    def open(self, uri: str, text: str) -> None:
        self.versions[uri] = 1
        self.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "yaml", "version": 1,
                                                              "text": text}})

    def change(self, uri: str, text: str) -> int:
        """Send the whole new text; returns the document's new version."""
        self.versions[uri] += 1
        self.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": self.versions[uri]},
                                               "contentChanges": [{"text": text}]})
        return self.versions[uri]

    def edit(self, uri: str, line: int, character: int, end_line: int, end_character: int, text: str) -> int:
        """Send one incremental change (a range replaced); returns the new version."""
        self.versions[uri] += 1
        self.notify("textDocument/didChange", {
            "textDocument": {"uri": uri, "version": self.versions[uri]},
            "contentChanges": [{"range": {"start": {"line": line, "character": character},
                                          "end": {"line": end_line, "character": end_character}}, "text": text}]})
        return self.versions[uri]

    def diagnostics(self, uri: str, version: int | None = None, timeout: float = 20.0) -> list[dict[str, Any]]:
        """The next diagnostics published for ``uri`` (for ``version`` when given)."""
        return self.wait_diagnostics(uri, version, timeout)[1]

    def wait_diagnostics(self, uri: str, version: int | None = None,
                         timeout: float = 20.0) -> tuple[float, list[dict[str, Any]]]:
        """(arrival time by ``time.perf_counter``, diagnostics) of the next matching publication."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise LspError(f"no diagnostics for {uri} (version {version}) within {timeout} s")
            try:
                at, message = self.notifications.get(timeout=left)
            except queue.Empty:
                continue
            params = message.get("params", {})
            if message.get("method") != "textDocument/publishDiagnostics" or params.get("uri") != uri:
                continue
            if version is not None and params.get("version") != version:
                continue
            return at, list(params["diagnostics"])

    def at(self, method: str, uri: str, line: int, character: int) -> Any:
        return self.request(method, {"textDocument": {"uri": uri}, "position": {"line": line,
                                                                                "character": character}})

    def code_actions(self, uri: str, line: int, character: int, end_line: int, end_character: int) -> Any:
        return self.request("textDocument/codeAction", {
            "textDocument": {"uri": uri},
            "range": {"start": {"line": line, "character": character},
                      "end": {"line": end_line, "character": end_character}},
            "context": {"diagnostics": []}})

    def close(self) -> int:
        """Shut the server down as an editor does; returns its exit code."""
        try:
            if self.process.poll() is None:
                self.request("shutdown", None, timeout=10)
                self.notify("exit", None)
                if self.process.stdin is not None:
                    self.process.stdin.close()  # end of input too, as an editor that quits does
            return self.process.wait(timeout=10)
        except (LspError, OSError, subprocess.TimeoutExpired):
            self.process.kill()
            return self.process.wait()
        finally:
            if self.process.stderr is not None:
                self.stderr = self.process.stderr.read().decode("utf-8", "replace")
            for stream in (self.process.stdin, self.process.stdout, self.process.stderr):
                if stream is not None:
                    stream.close()

    def __enter__(self) -> StdioClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
