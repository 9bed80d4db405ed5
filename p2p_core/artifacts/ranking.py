"""The candidates of one prompt, ranked best first, each with its score terms and picture."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact


class RankedCandidate(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    candidate: int = Field(description="index into the list of candidates as generated")
    score: float
    terms: dict[str, float] = Field(
        default_factory=dict, description="every term the score is made of, by name"
    )
    render_path: str | None = None


class Ranking(Artifact):
    kind: Literal["Ranking"] = "Ranking"
    ranker: str
    prompt: str
    entries: tuple[RankedCandidate, ...] = Field(description="best first")
    params: dict[str, Any] = Field(
        default_factory=dict, description="the ranker's settings, e.g. its weights or model"
    )
    views: tuple[str, ...] = Field(default=(), description="views rendered to score, if any")
    time_s: float = Field(default=0.0, ge=0)

    @property
    def best(self) -> int | None:
        """The chosen candidate: the first entry."""
        return self.entries[0].candidate if self.entries else None

    def with_renders(self, paths: Mapping[int, str]) -> Ranking:
        """A copy whose entries point at a picture of their candidate (by candidate index)."""
        entries = tuple(
            e.model_copy(update={"render_path": paths.get(e.candidate, e.render_path)})
            for e in self.entries
        )
        return self.model_copy(update={"entries": entries})

    def table(self) -> list[dict[str, Any]]:
        """One row per candidate, best first: rank, candidate, score, each term, render."""
        rows = []
        for rank, entry in enumerate(self.entries, start=1):
            row: dict[str, Any] = {"rank": rank, "candidate": entry.candidate,
                                   "score": round(entry.score, 6)}
            row.update({name: round(value, 6) for name, value in entry.terms.items()})
            row["render"] = entry.render_path or ""
            rows.append(row)
        return rows

    def to_markdown(self, image_urls: Mapping[int, str] | None = None) -> str:
        """A markdown page: the prompt, the chosen candidate, the table, and the pictures.

        ``image_urls``: where each candidate's picture is to be found by whoever shows the
        page (a ``data:`` URI for a page shown elsewhere than beside the run folder), by
        candidate index; None: each entry's ``render_path``, relative to the run folder."""
        rows = self.table()
        if image_urls is not None:
            rows = [{**row, "render": image_urls.get(row["candidate"], "")} for row in rows]
        lines = [f"# Ranking of {len(rows)} candidates ({self.ranker})", "",
                 f"Prompt: {self.prompt}", "", f"Chosen: candidate {self.best}", ""]
        if rows:
            columns = list(dict.fromkeys(c for row in rows for c in row if c != "render"))
            lines.append("| " + " | ".join(columns) + " |")
            lines.append("|" + "---|" * len(columns))
            lines += ["| " + " | ".join(str(row.get(c, "")) for c in columns) + " |"
                      for row in rows]
            lines.append("")
        for row in rows:
            if row["render"]:
                lines.append(f"![candidate {row['candidate']} (rank {row['rank']})]"
                             f"({row['render']})")
        return "\n".join(lines) + "\n"
