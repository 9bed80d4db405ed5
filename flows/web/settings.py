"""The web app's limits and folders, fixed when the app is created."""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")


class WebSettings(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    runs_dir: Path = Field(description="run folders live here (one per prompt, upload or plan)")
    configs_dir: Path | None = Field(
        default=None, description="config presets: every *.yaml at the top of this folder")
    max_prompt_chars: int = Field(default=500, ge=1, le=100_000)
    max_upload_bytes: int = Field(default=1_000_000, ge=1_000,
                                  description="largest design file a user may upload")
    max_upload_bricks: int = Field(default=2_000, ge=1,
                                   description="largest uploaded design, in bricks")
    upload_parse_timeout_s: float = Field(
        default=20.0, gt=0, le=600,
        description="longest an upload may take to parse (in a worker thread); then 400")
    max_active_runs: int = Field(default=2, ge=1, le=64,
                                 description="runs at once; more get HTTP 429 'busy'")
    allowed_hosts: tuple[str, ...] = Field(
        default=LOOPBACK_HOSTS,
        description="Host headers answered (DNS-rebinding guard); ('*',) answers any")

    @property
    def max_body_bytes(self) -> int:
        """A request body may hold an upload plus its small JSON envelope."""
        return self.max_upload_bytes + 64 * 1024
