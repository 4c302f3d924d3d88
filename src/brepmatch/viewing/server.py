"""The viewer's local web server (standard library only): the page, its static files, the scene
and, in review mode, the review file's judgements (GET) and new judgements (POST, saved at once).

Binds to 127.0.0.1 unless told otherwise (SPEC). One scene per server; the scene is built
before the server starts, so the page never waits on the kernel.

Hardened against other web pages in the same browser: a request whose ``Host`` is not the
address served is refused (DNS rebinding), every POST must carry the session's token (handed
to the page inside the scene, which another origin cannot read) and, when the browser sends
one, a same-origin ``Origin``; request bodies are capped at ``MAX_BODY`` bytes, and review
writes are serialised.
"""

from __future__ import annotations

import errno
import json
import secrets
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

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

    def __init__(
        self, address: tuple[str, int], scene: dict[Any, Any], review: dict[Any, Any] | None, review_path: str | None
    ) -> None:
        self.token = secrets.token_urlsafe(24)
        self.scene_bytes = json.dumps({**scene, "token": self.token}).encode()
        self.review = review
        self.review_path = review_path
        self.counts = {"original": scene["original"]["counts"], "updated": scene["updated"]["counts"]}
        self.lock = threading.Lock()
        super().__init__(address, Handler)

    def _address(self) -> tuple[str, int]:
        host, port = self.server_address[:2]
        return (host.decode() if isinstance(host, bytes) else str(host)), int(port)

    @property
    def url(self) -> str:
        host, port = self._address()
        return f"http://{host}:{port}/"

    def hosts(self) -> set[str] | None:
        """The ``Host`` values this server answers (None: any, when bound to every interface)."""
        host, port = self._address()
        if host in ("0.0.0.0", "::"):
            return None
        names = {host, "localhost"} if host in ("127.0.0.1", "::1") else {host}
        return {f"{n}:{port}" for n in names} | ({f"[{host}]:{port}"} if ":" in host else set())


class Handler(BaseHTTPRequestHandler):
    server: ViewerServer

    def log_message(self, fmt: str, *args: Any) -> None:  # quiet: the terminal shows only the URL
        return

    def _send(self, body: bytes, ctype: str, status: int = 200) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, data: Any, status: int = 200) -> None:
        self._send(json.dumps(data).encode(), TYPES[".json"], status)

    def _refused(self) -> bool:
        """Answer 403 (and return True) for a request with another ``Host``."""
        hosts = self.server.hosts()
        if hosts is not None and self.headers.get("Host", "") not in hosts:
            self._json({"error": "unknown Host: this viewer answers only its own address"}, HTTPStatus.FORBIDDEN)
            return True
        return False

    def _foreign_post(self) -> str | None:
        """Why a POST is not from the viewer's own page (None when it is)."""
        if not secrets.compare_digest(self.headers.get("X-Brepmatch-Token", ""), self.server.token):
            return "missing or wrong session token"
        origin = self.headers.get("Origin")
        if origin is not None and origin.rstrip("/") != f"http://{self.headers.get('Host', '')}":
            return f"cross-origin request from {origin}"
        return None

    def do_GET(self) -> None:  # noqa: N802 - http.server API
        if self._refused():
            return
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
        if self._refused():
            return
        why = self._foreign_post()
        if why:
            return self._json({"error": why}, HTTPStatus.FORBIDDEN)
        if self.path != "/api/review" or self.server.review is None:
            return self._json({"error": "not in review mode"}, HTTPStatus.NOT_FOUND)
        try:
            n = int(self.headers.get("Content-Length", "0"))
            if n > MAX_BODY:
                return self._json({"error": f"body over {MAX_BODY} bytes"}, HTTPStatus.REQUEST_ENTITY_TOO_LARGE)
            if n <= 0:
                raise ValueError("empty body")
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
                if self.server.review_path is not None:
                    rv.save_review(self.server.review, self.server.review_path)
                summary = rv.summary(self.server.review)
        except (ValueError, KeyError, TypeError) as exc:
            return self._json({"error": str(exc)}, HTTPStatus.BAD_REQUEST)
        self._json({"ok": True, "summary": summary})

    def _file(self, path: Path) -> None:
        self._send(path.read_bytes(), TYPES.get(path.suffix, "application/octet-stream"))


def make_server(
    scene: dict[Any, Any],
    host: str = "127.0.0.1",
    port: int = 0,
    review: dict[Any, Any] | None = None,
    review_path: str | None = None,
) -> ViewerServer:
    """A server for ``scene`` (port 0: any free port). A port in use is a BadInputError."""
    try:
        return ViewerServer((host, port), scene, review, review_path)
    except OSError as exc:
        if exc.errno in (errno.EADDRINUSE, errno.EACCES):
            raise BadInputError(f"port {port} on {host} is in use or not allowed; pick another with --port") from None
        raise
