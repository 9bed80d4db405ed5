"""What the page shows of a run, as JSON: progress, candidates, heat map, plan, downloads.

Files are offered by *name* (a key of :func:`run_files`), each mapped here to a path that was
checked to lie inside the run folder; nothing a user sends is ever used as a path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from p2p_core.artifact import Artifact
from p2p_core.artifacts import (
    Candidate,
    ExecutionReport,
    Ranking,
    RepairReport,
    RunSummary,
    TaskPlan,
    TemporalPlanGraph,
)
from p2p_core.errors import InputError
from p2p_core.instructions import InstructionBooklet
from p2p_core.run_folder import read_summary, summary_file
from p2p_flows.web.gantt import gantt
from p2p_flows.web.pipelines import INSTRUCTIONS_DIR
from p2p_flows.web.progress import run_progress
from p2p_flows.web.records import WebRun
from p2p_flows.web.store import inside

A = TypeVar("A", bound=Artifact)
VIDEO_SUFFIXES = (".mp4", ".webm", ".ogv", ".gif")
# download name -> (label, file in the instructions folder)
BOOKLET_FILES = {
    "instructions.pdf": ("Instructions (PDF)", "instructions.pdf"),
    "instructions.html": ("Instructions (HTML)", "instructions.html"),
    "design-steps.ldr": ("LDraw with steps (.ldr)", "design-steps.ldr"),
    "bricklink.xml": ("BrickLink wanted list (.xml)", "bricklink.xml"),
    "parts.csv": ("Parts list (.csv)", "parts.csv"),
}
DESIGN_FILES = {"design.ldr": ("LDraw (.ldr)", "best.ldr"),
                "design.txt": ("BrickGPT text (.txt)", "best.txt"),
                "design.json": ("p2p JSON (.json)", "best.json")}
REPAIRED_FILES = {"repaired.ldr": ("Repaired design, LDraw (.ldr)", "repaired.ldr"),
                  "repaired.json": ("Repaired design, p2p JSON (.json)", "repaired.json")}
DOWNLOAD_ORDER = ("design.ldr", "design.txt", "design.json", "repaired.ldr", "repaired.json",
                  "instructions.pdf",
                  "bricklink.xml", "design-steps.ldr", "instructions.html", "parts.csv")


def load_summary(run_dir: Path) -> RunSummary | None:
    """The run's summary; None when it has none or it cannot be read (yet)."""
    try:
        return read_summary(run_dir)
    except InputError:
        return None


def _artifact(run_dir: Path, relative: str | None, cls: type[A]) -> A | None:
    path = inside(run_dir, relative) if relative else None
    if path is None:
        return None
    try:
        return cls.load(path)
    except InputError:
        return None


def _video(run_dir: Path, summary: RunSummary) -> str | None:
    """The twin's video: the simulation report's ``video_path``, else a file by role."""
    report = _artifact(run_dir, summary_file(summary, "simulation"), ExecutionReport)
    candidates = [report.video_path] if report is not None and report.video_path else []
    candidates += [rel for role, rel in summary.files.items()
                   if "video" in role or rel.lower().endswith(VIDEO_SUFFIXES)]
    for relative in candidates:
        path = Path(relative)
        if path.is_absolute():
            try:
                relative = str(path.resolve().relative_to(run_dir.resolve()))
            except ValueError:
                continue
        if inside(run_dir, relative) is not None and relative.lower().endswith(VIDEO_SUFFIXES):
            return relative
    return None


def run_files(run_dir: Path, summary: RunSummary | None) -> dict[str, str]:
    """Every file the page may fetch: name -> path relative to the run folder (existing)."""
    table: dict[str, str] = {}
    if summary is not None:
        for name, (_, role) in DESIGN_FILES.items():
            if role in summary.files:
                table[name] = summary.files[role]
        for name, (_, role) in REPAIRED_FILES.items():
            relative = summary_file(summary, role)  # the built design, when it was edited
            if relative is not None:
                table[name] = relative
        if "best.heatmap" in summary.files:
            table["heatmap.png"] = summary.files["best.heatmap"]
        for role, relative in summary.files.items():
            if role.startswith("candidate") and role.endswith(".png"):
                table[f"candidate-{role[len('candidate'):-len('.png')]}.png"] = relative
        video = _video(run_dir, summary)
        if video is not None:
            table["video" + Path(video).suffix.lower()] = video
    for name, (_, file) in BOOKLET_FILES.items():
        table[name] = f"{INSTRUCTIONS_DIR}/{file}"
    table["viewer.html"] = f"{INSTRUCTIONS_DIR}/viewer.html"
    table["cover.png"] = f"{INSTRUCTIONS_DIR}/cover.png"
    return {name: rel for name, rel in table.items() if inside(run_dir, rel) is not None}


def _candidates(run_dir: Path, summary: RunSummary, base: str) -> list[dict[str, Any]]:
    ranking = _artifact(run_dir, summary.files.get("ranking"), Ranking)
    ranks = {e.candidate: (rank, e.score) for rank, e in
             enumerate(ranking.entries, start=1)} if ranking else {}
    result = []
    index = 0
    while f"candidate{index}" in summary.files:
        candidate = _artifact(run_dir, summary.files[f"candidate{index}"], Candidate)
        rank, score = ranks.get(index, (None, None))
        result.append({
            "index": index, "rank": rank, "score": score,
            "chosen": index == summary.best,
            "stable": candidate.stable if candidate else None,
            "n_bricks": len(candidate.design.bricks) if candidate else None,
            "seed": candidate.seed if candidate else None,
            "generator": candidate.generator if candidate else None,
            # the generator's check: True (an order came with it), False (none), None (unchecked)
            "build_order": (candidate.build_order.found
                            if candidate and candidate.build_order else None),
            "image": f"{base}/candidate-{index}.png"
            if f"candidate{index}.png" in summary.files else None,
        })
        index += 1
    return result


def repair_view(run_dir: Path, summary: RunSummary) -> dict[str, Any] | None:
    """What the repairer did to the run's design (None: it was not called): every edit,
    the share of bricks changed, or why no edit made it buildable."""
    report = _artifact(run_dir, summary_file(summary, "repair"), RepairReport)
    if report is None:
        return None
    return {
        "buildable": report.buildable, "repaired": report.repaired,
        "bricks_changed": report.bricks_changed, "share_changed": report.share_changed,
        "voxels_added": report.voxels_added, "voxels_removed": report.voxels_removed,
        "reason": report.reason or None,
        "edits": [{"kind": e.kind, "note": e.note, "bricks_removed": e.bricks_removed,
                   "bricks_added": e.bricks_added, "voxels_added": e.voxels_added,
                   "voxels_removed": e.voxels_removed} for e in report.edits],
    }


def stopped_at(summary: RunSummary) -> str | None:
    """The stage at which the chain of the run's best design stopped, if it did."""
    for fallback in summary.fallbacks:
        if fallback.candidate == summary.best:
            return fallback.stage
    if summary.design_file is not None and summary.error and ":" in summary.error:
        return summary.error.split(":", 1)[0]
    return None


def missing_because(summary: RunSummary | None, record: WebRun | None, plugin: str,
                    what: str) -> str:
    """Why the run has no schedule / no video, as precisely as the run folder tells."""
    if record is not None and record.config and record.config.get(plugin, True) is None:
        return f"not available: the {plugin} stage is not configured (null in the config)"
    stage = stopped_at(summary) if summary is not None else None
    if stage is not None:
        return f"not available: the chain stopped at {stage} before it"
    return f"not available: the run has no {what}"


def _plan(run_dir: Path, summary: RunSummary | None, files: dict[str, str],
          base: str, record: WebRun | None) -> dict[str, Any]:
    booklet = _artifact(run_dir, f"{INSTRUCTIONS_DIR}/instructions.json", InstructionBooklet)
    plan: dict[str, Any] = {
        "viewer": f"{base}/viewer.html" if "viewer.html" in files else None,
        "cover": f"{base}/cover.png" if "cover.png" in files else None,
        "steps": None, "order_note": None,
        "gantt": None,
        "gantt_note": missing_because(summary, record, "scheduler", "arm schedule (TPG)"),
        "video": None,
        "video_note": missing_because(summary, record, "robot", "video of the twin"),
        "simulation": None,
    }
    if booklet is not None:
        plan["order_note"] = booklet.order_note
        plan["steps"] = [{"number": s.number, "layer": s.layer, "hold": s.hold,
                          "add": [line.label for line in s.add], "hints": list(s.hints)}
                         for s in booklet.steps]
    if summary is None:
        return plan
    tpg = _artifact(run_dir, summary_file(summary, "tpg"), TemporalPlanGraph)
    if tpg is not None:
        task_plan = _artifact(run_dir, summary_file(summary, "allocation"), TaskPlan)
        plan["gantt"], plan["gantt_note"] = gantt(tpg, task_plan), None
    report = _artifact(run_dir, summary_file(summary, "simulation"), ExecutionReport)
    if report is not None:
        plan["simulation"] = {"success": report.success, "makespan_s": report.makespan_s,
                              "collisions": report.collisions, "backend": report.backend}
        plan["video_note"] = "not available: the twin ran without recording a video"
    video = next((n for n in files if n.startswith("video.")), None)
    if video is not None:
        plan["video"], plan["video_note"] = f"{base}/{video}", None
    return plan


def run_view(run_id: str, run_dir: Path, record: WebRun | None) -> dict[str, Any]:
    summary = load_summary(run_dir)
    files = run_files(run_dir, summary)
    base = f"/api/runs/{run_id}/files"
    labels = {**BOOKLET_FILES, **DESIGN_FILES, **REPAIRED_FILES}
    view: dict[str, Any] = {
        "run_id": run_id,
        "kind": record.kind if record else ("prompt" if summary and summary.prompt else "design"),
        "state": record.state if record else ("completed" if summary else "unknown"),
        "stage": record.stage if record else None,
        "error": record.error if record else None,
        "prompt": record.prompt if record else (summary.prompt if summary else None),
        "preset": record.preset if record else None,
        "parent": {"run_id": record.parent, "candidate": record.candidate}
        if record and record.parent else None,
        "progress": run_progress(run_dir, record),
        "summary": None, "candidates": [], "heatmap": None, "repair": None,
        "downloads": [{"name": n, "label": labels[n][0], "url": f"{base}/{n}?download=1"}
                      for n in DOWNLOAD_ORDER if n in files],
    }
    if summary is not None:
        view["summary"] = summary.model_dump(
            mode="json", include={"status", "best", "stable", "buildable", "simulated",
                                  "fallbacks", "times_s", "error"})
        view["candidates"] = _candidates(run_dir, summary, base)
        view["repair"] = repair_view(run_dir, summary)
        view["heatmap"] = f"{base}/heatmap.png" if "heatmap.png" in files else None
    view["plan"] = _plan(run_dir, summary, files, base, record)
    return view
