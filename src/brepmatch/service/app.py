"""The HTTP JSON API of ``brepmatch serve`` (FastAPI; OpenAPI at ``/docs`` and ``/openapi.json``).

Requests run in a pool of worker processes, each of which loaded the model once: as many as
the CPUs this process may use, unless told otherwise, each with one PyTorch thread (two
threads each would spin against each other, :mod:`brepmatch.threads`). Files come as
multipart uploads (at most ``max_upload_mb`` each, written to a temporary folder and removed
after the request) or as paths under ``root`` (refused outside it, or when no root is set).

Errors are one line in ``{"detail": ...}``: 400 bad input (a damaged file, a bad reference),
403 a path outside the root, 404 no such file, 413 an upload over the limit, 422 a malformed
request, 504 over the per-request time limit.
"""

from __future__ import annotations

import asyncio
import json
import multiprocessing as mp
import shutil
import tempfile
from collections.abc import AsyncIterator, Callable
from concurrent.futures import ProcessPoolExecutor
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from fastapi import APIRouter, FastAPI, File, Form, HTTPException, Request, UploadFile
from fastapi.responses import FileResponse
from starlette.background import BackgroundTask

from brepmatch import __version__
from brepmatch.service import jobs
from brepmatch.settings import ReadLimits
from brepmatch.threads import cpus
from brepmatch.vocabulary import DEFAULT_METHOD, METHOD_NAMES


@dataclass(frozen=True)
class Settings:
    """How a service runs: the folder paths may name (None: uploads only), the largest
    upload (MB), the time one request may take (s), the worker processes (0: in the serving
    process, for tests), how each file is read, and the weights files of the learned matcher
    and the contrastive baseline (None: the shipped ones)."""

    root: Path | None = None
    max_upload_mb: float = 64.0
    timeout_s: float = 300.0
    workers: int = 0
    limits: ReadLimits = ReadLimits()
    weights: tuple[str | None, str | None] = (None, None)


class _Inputs:
    """The files of one request, on disk: uploads saved to a temporary folder, paths checked."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.tmp = Path(tempfile.mkdtemp(prefix="brepmatch-serve-"))
        self.shown: dict[str, str] = {}  # saved path -> the name the client gave

    def name(self, saved: str) -> str | None:
        """The name the client gave an upload saved at ``saved`` (None for a path it named)."""
        return self.shown.get(saved)

    def explain(self, message: str) -> str:
        """A worker's message with saved uploads named as the client named them."""
        for saved, name in self.shown.items():
            message = message.replace(saved, name)
        return message

    def close(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)

    async def file(self, name: str, upload: UploadFile | None, path: str | None) -> str:
        if (upload is None) == (path is None):
            raise HTTPException(422, f"give either the file '{name}' or '{name}_path'")
        if path is not None:
            return self._path(path)
        assert upload is not None  # one of the two, checked above
        limit = int(self.settings.max_upload_mb * 1024 * 1024)
        out = self.tmp / f"{name}{Path(upload.filename or '').suffix[:8]}"
        self.shown[str(out)] = Path(upload.filename or name).name or name
        size = 0
        with open(out, "wb") as fh:
            while chunk := await upload.read(1 << 20):
                size += len(chunk)
                if size > limit:
                    raise HTTPException(413, f"'{name}' is larger than {self.settings.max_upload_mb:g} MB")
                fh.write(chunk)
        return str(out)

    def _path(self, path: str) -> str:
        root = self.settings.root
        if root is None:
            raise HTTPException(403, "paths are not accepted: this service was started without --root")
        p = (root / path).resolve() if not Path(path).is_absolute() else Path(path).resolve()
        if not p.is_relative_to(root.resolve()):
            raise HTTPException(403, f"{path} is outside the service's root")
        if not p.is_file():
            raise HTTPException(404, f"no such file under the root: {path}")
        return str(p)


router = APIRouter()


@asynccontextmanager
async def _lifespan(app: FastAPI) -> AsyncIterator[None]:
    """Start (and warm) the worker processes before the first request; stop them at the end."""
    settings, pool = app.state.settings, app.state.pool
    if settings.workers > 0:
        ctx = mp.get_context("forkserver")
        pool["p"] = ProcessPoolExecutor(
            settings.workers, mp_context=ctx, initializer=jobs.warm, initargs=(1, settings.weights)
        )
        await asyncio.gather(*(asyncio.wrap_future(pool["p"].submit(sum, ())) for _ in range(settings.workers)))
    yield
    if "p" in pool:
        pool["p"].shutdown(cancel_futures=True)


async def _run(request: Request, files: _Inputs, fn: Callable[..., Any], *args: Any) -> Any:
    """Run a job in a worker (or a thread) within the time limit; a job's bad input is a 400."""
    settings, pool = request.app.state.settings, request.app.state.pool
    if "p" in pool:
        future = asyncio.wrap_future(pool["p"].submit(fn, *args))
    else:
        future = asyncio.get_running_loop().run_in_executor(None, fn, *args)
    try:
        status, value = await asyncio.wait_for(future, settings.timeout_s)
    except TimeoutError:
        raise HTTPException(504, f"the request took longer than {settings.timeout_s:g} s") from None
    if status != "ok":
        raise HTTPException(400, files.explain(value))
    return value


@router.get("/health")
async def health(request: Request) -> dict[Any, Any]:
    """Liveness, the version and the worker processes."""
    return {"status": "ok", "version": __version__, "workers": request.app.state.settings.workers}


@router.post("/match")
async def match(
    request: Request,
    original: Annotated[UploadFile | None, File()] = None,
    updated: Annotated[UploadFile | None, File()] = None,
    original_path: Annotated[str | None, Form()] = None,
    updated_path: Annotated[str | None, Form()] = None,
    method: Annotated[str, Form()] = DEFAULT_METHOD,
    threshold: Annotated[float | None, Form(ge=0.0, le=1.0)] = None,
    align: Annotated[bool, Form()] = True,
) -> dict[Any, Any]:
    """Match ``updated`` to ``original``: the matches file, format version 2."""
    _check_method(method)
    files = _Inputs(request.app.state.settings)
    try:
        a = await files.file("original", original, original_path)
        b = await files.file("updated", updated, updated_path)
        settings = request.app.state.settings
        names = (files.name(a), files.name(b))
        return await _run(request, files, jobs.match_job, a, b, method, threshold, align, settings.limits, names)
    finally:
        files.close()


@router.post("/inspect")
async def inspect(
    request: Request,
    file: Annotated[UploadFile | None, File()] = None,
    file_path: Annotated[str | None, Form()] = None,
) -> dict[Any, Any]:
    """Every face, edge and vertex of one part (``inspect --json``)."""
    files = _Inputs(request.app.state.settings)
    try:
        path = await files.file("file", file, file_path)
        limits = request.app.state.settings.limits
        return await _run(request, files, jobs.inspect_job, path, limits, files.name(path))
    finally:
        files.close()


@router.post("/transfer")
async def transfer(
    request: Request,
    original: Annotated[UploadFile | None, File()] = None,
    updated: Annotated[UploadFile | None, File()] = None,
    original_path: Annotated[str | None, Form()] = None,
    updated_path: Annotated[str | None, Form()] = None,
    refs: Annotated[str | None, Form(description="JSON list of references")] = None,
    step: Annotated[bool, Form(description="answer with the STEP file, attributes carried")] = False,
    method: Annotated[str, Form()] = DEFAULT_METHOD,
) -> Any:
    """Answers for references (``refs``), or the updated part as STEP with the original's
    names, colours and layers carried over (``step=true``)."""
    _check_method(method)
    ref_list = _parse_refs(refs) if refs is not None else None
    if ref_list is None and not step:
        raise HTTPException(422, "nothing to do: give refs, step=true, or both")
    files = _Inputs(request.app.state.settings)
    try:
        a = await files.file("original", original, original_path)
        b = await files.file("updated", updated, updated_path)
        out = str(files.tmp / "transferred.step") if step else None
        settings = request.app.state.settings
        names = (files.name(a), files.name(b))
        result = await _run(request, files, jobs.transfer_job, a, b, ref_list, out, method, settings.limits, names)
        if out is None:
            return result
        kept = Path(tempfile.mkdtemp(prefix="brepmatch-serve-out-")) / "transferred.step"
        shutil.move(out, kept)
        return FileResponse(
            kept, media_type="application/step", filename="transferred.step", background=_cleanup(kept.parent)
        )
    finally:
        files.close()


def make_app(settings: Settings = Settings()) -> FastAPI:
    """The FastAPI application (see the module): the routes above, ``settings`` and the worker
    pool on ``app.state``."""
    app = FastAPI(
        title="brepmatch",
        version=__version__,
        description="Which faces, edges and vertices of an updated B-rep part correspond to the original's.",
        lifespan=_lifespan,
    )
    app.state.settings = settings
    app.state.pool = {}
    app.include_router(router)
    return app


def _cleanup(folder: Path) -> BackgroundTask:

    return BackgroundTask(shutil.rmtree, folder, ignore_errors=True)


def _check_method(method: str) -> None:
    if method not in METHOD_NAMES:
        raise HTTPException(422, f"unknown method {method!r} (one of {', '.join(METHOD_NAMES)})")


def _parse_refs(text: str) -> list[Any]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise HTTPException(422, f"refs is not JSON ({exc})") from None
    refs = data.get("refs") if isinstance(data, dict) else data
    if not isinstance(refs, list):
        raise HTTPException(422, 'refs must be a list of references, or {"refs": [...]}')
    return refs


def default_workers() -> int:
    """Worker processes by default: one per CPU this process may use."""
    return cpus()
