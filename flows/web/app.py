"""The web interface: FastAPI routes over run folders, flows in background threads.

Routes (JSON unless said otherwise; every error is ``{"error": "one line"}``):

| route | does |
|---|---|
| ``GET /`` | the page (plain HTML/CSS/JS from ``static/``, nothing from the network) |
| ``GET /api/info`` | limits, presets, runs in progress |
| ``POST /api/runs`` ``{"prompt", "preset"?}`` | start a prompt run → 202 ``{"run_id"}`` |
| ``POST /api/designs`` ``{"filename", "content", "preset"?}`` | plan an uploaded design |
| ``POST /api/runs/{id}/candidates/{k}/plan`` | plan candidate ``k`` of a run instead |
| ``GET /api/runs`` | recent runs |
| ``GET /api/runs/{id}`` | one run: progress, candidates, heat map, plan, downloads |
| ``GET /api/runs/{id}/files/{name}`` | a file of the run by name (``?download=1`` to save) |

Limits: 400 bad input (too long a prompt, a malformed or unsupported upload, an unknown
preset, an upload that takes too long to parse, a Host header not answered), 404 unknown run
or file, 405 wrong method, 413 body over the cap, 415 not JSON, 429 every run slot taken
("busy"); a bug is a JSON 500, never a plain-text page. Run ids are made by the server and
checked on every request. Uploads are parsed in a worker thread with a time bound, so one
hostile file never holds the event loop (the readers bound its work, so the thread ends).
"""

from __future__ import annotations

import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any, TypeVar

import anyio
import anyio.to_thread
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from p2p_core.bricks import BrickDesign
from p2p_core.config import P2PConfig, build_config
from p2p_core.errors import InputError
from p2p_core.formats import save_design
from p2p_core.generation.prompt import validate_prompt
from p2p_core.validation import validate_design
from p2p_flows.web.hosts import JsonTrustedHost
from p2p_flows.web.jobs import Busy, JobManager
from p2p_flows.web.pipelines import Pipelines, PrefectPipelines, run_job
from p2p_flows.web.presets import Presets
from p2p_flows.web.records import WebRun, load_record, save_record
from p2p_flows.web.settings import WebSettings
from p2p_flows.web.store import RunStore, UnknownRun, inside
from p2p_flows.web.uploads import TooLarge, parse_upload, read_body
from p2p_flows.web.views import load_summary, run_files, run_view

B = TypeVar("B", bound=BaseModel)
T = TypeVar("T")
STATIC = Path(str(files("p2p_flows.web").joinpath("static")))
INPUT_DESIGN = "input.json"
RETRY_AFTER_S = 15
MEDIA_TYPES = {
    ".png": "image/png", ".gif": "image/gif", ".pdf": "application/pdf",
    ".html": "text/html; charset=utf-8", ".ldr": "text/plain; charset=utf-8",
    ".txt": "text/plain; charset=utf-8", ".json": "application/json",
    ".xml": "application/xml", ".csv": "text/csv; charset=utf-8",
    ".mp4": "video/mp4", ".webm": "video/webm", ".ogv": "video/ogg",
}
APP_CSP = ("default-src 'self'; img-src 'self' data:; media-src 'self'; frame-src 'self'; "
           "script-src 'self'; style-src 'self'; base-uri 'none'; form-action 'none'; "
           "frame-ancestors 'none'")
# Pages we generate (viewer, booklet) carry their script and style inline; they may load
# nothing else.
PAGE_CSP = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
            "img-src data:; base-uri 'none'; form-action 'none'; frame-ancestors 'self'")


class _Body(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PromptRequest(_Body):
    prompt: str = Field(max_length=100_000)
    preset: str | None = Field(default=None, max_length=100)


class UploadRequest(_Body):
    filename: str = Field(max_length=255)
    content: str
    preset: str | None = Field(default=None, max_length=100)


@dataclass
class Server:
    settings: WebSettings
    store: RunStore
    presets: Presets
    jobs: JobManager
    pipelines: Pipelines

    async def body(self, request: Request, model: type[B]) -> B:
        if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
            raise _NotJson()
        raw = await read_body(request, self.settings.max_body_bytes)
        try:
            # pydantic's JSON parser also refuses lone surrogates ("\ud800"): no text
            return model.model_validate_json(raw)
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(p) for p in first["loc"]) or "body"
            raise InputError(f"malformed request: {where}: {first['msg']}") from None

    async def off_loop(self, work: Callable[[], T]) -> T:
        """``work()`` in a worker thread within the upload time bound. Past the bound the
        request is answered and the thread is left to finish alone: the readers bound its
        work, and the event loop never waits for it."""
        limit = self.settings.upload_parse_timeout_s
        try:
            with anyio.fail_after(limit):
                return await anyio.to_thread.run_sync(work, abandon_on_cancel=True)
        except TimeoutError:
            raise InputError(f"upload: reading the design took over {limit:g} s, the most "
                             "this server spends on one; send a smaller design") from None

    def start(self, label: str, record: WebRun, config: P2PConfig, *,
              prepare: Callable[[Path], object], flow: Callable[[Path], None],
              title: str) -> str:
        """Reserve a slot, make the run folder, write the record, start the job."""
        slot = self.jobs.reserve()
        run_id: str
        try:
            run_id, run_dir = self.store.create(label)
            prepare(run_dir)
            save_record(run_dir, record)
        except BaseException:
            slot.release()
            raise
        self.jobs.start(slot, run_id, lambda: run_job(
            run_dir, record, config, lambda: flow(run_dir), title=title))
        return run_id


class _NotJson(InputError):
    pass


def _error(status: int, message: str, headers: dict[str, str] | None = None) -> JSONResponse:
    # a message may quote the input, lone surrogates and all: it must still encode as UTF-8
    text = message.encode("utf-8", "backslashreplace").decode("utf-8")
    return JSONResponse({"error": text}, status_code=status, headers=headers)


def _install_errors(app: FastAPI) -> None:
    @app.exception_handler(Busy)
    async def busy(request: Request, exc: Busy) -> JSONResponse:
        return _error(429, str(exc), {"Retry-After": str(RETRY_AFTER_S)})

    @app.exception_handler(InputError)
    async def bad_input(request: Request, exc: InputError) -> JSONResponse:
        status = 413 if isinstance(exc, TooLarge) else 404 if isinstance(exc, UnknownRun) \
            else 415 if isinstance(exc, _NotJson) else 400
        message = "send JSON (Content-Type: application/json)" if status == 415 else str(exc)
        return _error(status, message)

    @app.exception_handler(RequestValidationError)
    async def invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        first = exc.errors()[0] if exc.errors() else {"loc": (), "msg": "invalid request"}
        where = ".".join(str(p) for p in first["loc"])
        return _error(400, f"malformed request: {where}: {first['msg']}")

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        return _error(exc.status_code, str(exc.detail))

    @app.exception_handler(Exception)
    async def bug(request: Request, exc: Exception) -> JSONResponse:
        # a bug, not the input's fault: still JSON, and no traceback in the answer
        return _error(500, f"internal error: {exc.__class__.__name__} (see the server log)")


def _install_headers(app: FastAPI) -> None:
    @app.middleware("http")
    async def headers(request: Request, call_next: Any) -> Response:
        response: Response = await call_next(request)
        response.headers.setdefault("Content-Security-Policy", APP_CSP)
        response.headers["X-Content-Type-Options"] = "nosniff"
        response.headers["Referrer-Policy"] = "no-referrer"
        response.headers.setdefault("Cache-Control", "no-store")
        return response


def create_app(settings: WebSettings, pipelines: Pipelines | None = None) -> FastAPI:
    server = Server(settings, RunStore(settings.runs_dir), Presets(settings.configs_dir),
                    JobManager(settings.max_active_runs), pipelines or PrefectPipelines())
    mark_interrupted(server.store)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        yield
        # the job threads die with the process: their records say so
        mark_interrupted(server.store, server.jobs.running())

    app = FastAPI(title="p2p", docs_url=None, redoc_url=None, openapi_url=None,
                  lifespan=lifespan)
    app.state.server = server
    _install_errors(app)
    _install_headers(app)
    if "*" not in settings.allowed_hosts:
        app.add_middleware(JsonTrustedHost, allowed_hosts=settings.allowed_hosts)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    _install_pages(app, server)
    _install_starts(app, server)
    _install_reads(app, server)
    return app


def _install_pages(app: FastAPI, server: Server) -> None:
    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", media_type="text/html; charset=utf-8")

    @app.get("/api/info")
    async def info() -> dict[str, Any]:
        s = server.settings
        return {"presets": server.presets.names(), "max_prompt_chars": s.max_prompt_chars,
                "max_upload_bytes": s.max_upload_bytes, "max_active_runs": s.max_active_runs,
                "active_runs": server.jobs.active}


def _install_starts(app: FastAPI, server: Server) -> None:
    @app.post("/api/runs", status_code=202)
    async def start_prompt(request: Request) -> dict[str, str]:
        body = await server.body(request, PromptRequest)
        preset, config = server.presets.load(body.preset)
        limit = min(server.settings.max_prompt_chars, config.run.max_prompt_chars)
        prompt = validate_prompt(body.prompt, limit)
        record = WebRun(kind="prompt", prompt=prompt, preset=preset,
                        config=config.model_dump(mode="json"))
        run_id = server.start(
            prompt, record, config, prepare=lambda run_dir: None,
            flow=lambda run_dir: server.pipelines.prompt(prompt, config, run_dir), title=prompt)
        return {"run_id": run_id}

    @app.post("/api/designs", status_code=202)
    async def start_upload(request: Request) -> dict[str, str]:
        body = await server.body(request, UploadRequest)
        s = server.settings

        def read() -> tuple[str, P2PConfig, BrickDesign, str]:
            preset, config = server.presets.load(body.preset)
            design, fmt = parse_upload(body.filename, body.content, limit=s.max_upload_bytes,
                                       max_bricks=s.max_upload_bricks,
                                       inventory=config.inventory, world=None)
            return preset, config, design, fmt

        preset, config, design, fmt = await server.off_loop(read)
        record = WebRun(kind="design", preset=preset, upload_format=fmt,
                        config=config.model_dump(mode="json"))
        return {"run_id": _start_design(server, "upload", record, config, design,
                                        f"uploaded design (.{fmt})")}

    @app.post("/api/runs/{run_id}/candidates/{index}/plan", status_code=202)
    def plan_candidate(run_id: str, index: int) -> dict[str, str]:
        parent_dir = server.store.path(run_id)
        summary = load_summary(parent_dir)
        relative = summary.files.get(f"candidate{index}.json") if summary else None
        path = inside(parent_dir, relative) if relative else None
        if summary is None or path is None:
            raise UnknownRun(f"run {run_id} has no candidate {index}")
        parent = load_record(parent_dir)
        config = build_config(parent.config) if parent and parent.config else \
            server.presets.load(None)[1]
        design = BrickDesign.load(path)
        validate_design(design, config.inventory, source=f"candidate {index}")
        record = WebRun(kind="candidate", prompt=summary.prompt, parent=run_id,
                        candidate=index, preset=parent.preset if parent else "",
                        config=config.model_dump(mode="json"))
        title = f"{summary.prompt or 'design'} (candidate {index})"
        return {"run_id": _start_design(server, f"candidate-{index}", record, config, design,
                                        title)}


def _start_design(server: Server, label: str, record: WebRun, config: P2PConfig,
                  design: BrickDesign, title: str) -> str:
    return server.start(
        label, record, config,
        prepare=lambda run_dir: save_design(design, run_dir / INPUT_DESIGN),
        flow=lambda run_dir: server.pipelines.design(run_dir / INPUT_DESIGN, config, run_dir),
        title=title)


def _install_reads(app: FastAPI, server: Server) -> None:
    @app.get("/api/runs")
    def list_runs() -> dict[str, Any]:
        runs = []
        for run_id in server.store.ids():
            run_dir = server.store.path(run_id)
            record = load_record(run_dir)
            summary = load_summary(run_dir) if record is None else None
            runs.append({
                "run_id": run_id, "kind": record.kind if record else "cli",
                "state": record.state if record else (summary.status if summary else "unknown"),
                "prompt": record.prompt if record else (summary.prompt if summary else None),
                "candidate": record.candidate if record else None,
            })
        return {"runs": runs}

    @app.get("/api/runs/{run_id}")
    def read_run(run_id: str) -> dict[str, Any]:
        run_dir = server.store.path(run_id)
        view: dict[str, Any] = run_view(run_id, run_dir, load_record(run_dir))
        return view

    @app.get("/api/runs/{run_id}/files/{name}")
    def read_file(run_id: str, name: str, download: int = 0) -> Response:
        run_dir = server.store.path(run_id)
        relative = run_files(run_dir, load_summary(run_dir)).get(name)
        path = inside(run_dir, relative) if relative else None
        if path is None:
            raise UnknownRun(f"run {run_id} has no file {name[:60]!r}")
        headers = {"Cache-Control": "no-cache"}
        if path.suffix == ".html":
            headers["Content-Security-Policy"] = PAGE_CSP
        if download:
            headers["Content-Disposition"] = f'attachment; filename="p2p-{run_id}-{name}"'
        return FileResponse(path, media_type=MEDIA_TYPES.get(path.suffix.lower(),
                                                             "application/octet-stream"),
                            headers=headers)


def mark_interrupted(store: RunStore, run_ids: list[str] | None = None) -> None:
    """Runs a stopped server left going can never finish: say so in their records (all
    unfinished runs in the folder, or just ``run_ids``)."""
    for run_id in store.ids(limit=10_000) if run_ids is None else run_ids:
        run_dir = store.path(run_id)
        record = load_record(run_dir)
        if record is not None and record.state in ("queued", "running"):
            save_record(run_dir, record.model_copy(update={
                "state": "failed", "stage": None, "finished_s": time.time(),
                "error": "interrupted: the server stopped before the run finished"}))


def wait_for_runs(app: FastAPI, timeout_s: float | None = None) -> None:
    """Block until the app's runs have finished (tests, and a clean shutdown)."""
    app.state.server.jobs.join(timeout_s)
