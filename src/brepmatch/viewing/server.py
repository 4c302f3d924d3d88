"""The viewer's local web server (standard library only): the page, its static files, the scene
and, in review mode, the review file's judgements (GET) and new judgements (POST, saved at once).

Binds to 127.0.0.1 unless told otherwise (SPEC). One scene per server; the scene is built
before the server starts, so the page never waits on the kernel.
"""

from __future__ import annotations

import errno
import json
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from brepmatch.errors import BadInputError
from brepmatch.viewing import review as rv

STATIC = Path(__file__).resolve().parent / "static"
TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".json": "application/json",
}
MAX_BODY = 1 << 16


class ViewerServer(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, address, scene: dict, review: dict | None, review_path: str | None) -> None:
        self.scene_bytes = json.dumps(scene).encode()
        self.review = review
        self.review_path = review_path
        self.counts = {"original": scene["original"]["counts"], "updated": scene["updated"]["counts"]}
        self.lock = threading.Lock()
        super().__init__(address, Handler)

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"


class Handler(BaseHTTPRequestHandler):
    server: ViewerServer

    def log_message(self, fmt, *args) -> None:  # quiet: the terminal shows only the URL
        return

    def _send(self, body: bytes, ctype: str, status: int = 200) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, data, status: int = 200) -> None:
        self._send(json.dumps(data).encode(), TYPES[".json"], status)

    def do_GET(self) -> None:  # noqa: N802 - http.server API
        path = self.path.split("?", 1)[0]
        if path in ("/", "/index.html"):
            return self._file(STATIC / "index.html")
        if path == "/api/scene":
            return self._send(self.server.scene_bytes, TYPES[".json"])
        if path == "/api/review":
            if self.server.review is None:
                return self._json({"review": None})
            with self.server.lock:
                return self._json({"review": self.server.review, "summary": rv.summary(self.server.review)})
        if path.startswith("/static/"):
            target = (STATIC / path[len("/static/") :]).resolve()
            if STATIC in target.parents and target.is_file():
                return self._file(target)
        self._json({"error": "not found"}, HTTPStatus.NOT_FOUND)

    def do_POST(self) -> None:  # noqa: N802 - http.server API
        if self.path != "/api/review" or self.server.review is None:
            return self._json({"error": "not in review mode"}, HTTPStatus.NOT_FOUND)
        try:
            n = int(self.headers.get("Content-Length", "0"))
            if not 0 < n <= MAX_BODY:
                raise ValueError("empty or oversized body")
            body = json.loads(self.rfile.read(n))
            with self.server.lock:
                rv.judge(
                    self.server.review,
                    body["kind"],
                    int(body["updated"]),
                    body.get("verdict"),
                    None if body.get("original") is None else int(body["original"]),
                    self.server.counts,
                )
                rv.save_review(self.server.review, self.server.review_path)
                summary = rv.summary(self.server.review)
        except (ValueError, KeyError, TypeError) as exc:
            return self._json({"error": str(exc)}, HTTPStatus.BAD_REQUEST)
        self._json({"ok": True, "summary": summary})

    def _file(self, path: Path) -> None:
        self._send(path.read_bytes(), TYPES.get(path.suffix, "application/octet-stream"))


def make_server(
    scene: dict, host: str = "127.0.0.1", port: int = 0, review: dict | None = None, review_path: str | None = None
) -> ViewerServer:
    """A server for ``scene`` (port 0: any free port). A port in use is a BadInputError."""
    try:
        return ViewerServer((host, port), scene, review, review_path)
    except OSError as exc:
        if exc.errno in (errno.EADDRINUSE, errno.EACCES):
            raise BadInputError(f"port {port} on {host} is in use or not allowed; pick another with --port") from None
        raise
