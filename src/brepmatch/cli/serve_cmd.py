"""``brepmatch serve [--host 127.0.0.1] [--port 8766] [--root DIR] [--workers N]``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from brepmatch.errors import BadInputError

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "serve",
        help="run the matcher as a warm HTTP JSON service (match, inspect, transfer)",
        description="Serve match, inspect and transfer over HTTP (FastAPI; OpenAPI at /docs) with "
        "the model loaded once per worker process. Files are uploaded, or named by path under --root.",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8766, help="port (default 8766)")
    p.add_argument("--root", help="folder that requests may name files in by path (default: uploads only)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: the CPUs allowed)")
    p.add_argument("--max-upload-mb", type=float, default=64.0, help="largest upload accepted, MB (default 64)")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds one request may take (default 300)")
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.extras import need

    need("serve", "serve")
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    import uvicorn

    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.service.app import Settings, default_workers, make_app

    root = Path(args.root) if args.root else None
    if root is not None and not root.is_dir():
        raise BadInputError("--root must be a folder", args.root)
    workers = default_workers() if args.workers is None else args.workers
    if workers < 1 or args.max_upload_mb <= 0 or args.timeout <= 0:
        raise BadInputError("--workers, --max-upload-mb and --timeout must be positive")
    settings = Settings(
        root=root,
        max_upload_mb=args.max_upload_mb,
        timeout_s=args.timeout,
        workers=workers,
        limits=args.limits,
        weights=(args.env.model, args.env.clr_model),
    )
    app = make_app(settings)
    if not args.quiet:
        print(f"brepmatch serve: http://{args.host}:{args.port} ({workers} workers; API description at /docs)")
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning" if args.quiet else "info")
    return 0
