"""The Host-header guard (DNS rebinding), answering in JSON like every other error.

Starlette's ``TrustedHostMiddleware`` does the same check but answers a plain-text 400; the
web app promises ``{"error": ...}`` for every error, so the guard is ours. Patterns are as
there: a name (``localhost``), an address (``127.0.0.1``, ``[::1]``), ``*.example.com``, or
``*`` for any (then the guard is not installed at all).
"""

from __future__ import annotations

from collections.abc import Sequence

from starlette.datastructures import Headers
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Receive, Scope, Send


def host_name(header: str | None) -> str | None:
    """The host of a Host header without its port, lower-case; None when malformed."""
    if not header:
        return None
    value = header.strip().lower()
    if value.startswith("["):  # an IPv6 address: [::1]:8000
        end = value.find("]")
        if end < 0:
            return None
        name, rest = value[:end + 1], value[end + 1:]
    else:
        name, colon, port = value.partition(":")
        rest = colon + port
    if rest and not (rest.startswith(":") and rest[1:].isdigit()):
        return None
    return name or None


def host_allowed(name: str, patterns: Sequence[str]) -> bool:
    bare = name.strip("[]")
    for pattern in (p.lower() for p in patterns):
        if pattern == "*" or name == pattern or bare == pattern.strip("[]"):
            return True
        if pattern.startswith("*.") and name.endswith(pattern[1:]):
            return True
    return False


class JsonTrustedHost:
    """Answers a request whose Host header is not allowed with HTTP 400 and a JSON error."""

    def __init__(self, app: ASGIApp, allowed_hosts: Sequence[str]) -> None:
        self.app = app
        self.allowed_hosts = tuple(allowed_hosts)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        header = Headers(scope=scope).get("host")
        name = host_name(header)
        if name is not None and host_allowed(name, self.allowed_hosts):
            await self.app(scope, receive, send)
            return
        shown = repr(header)[:80] if header is not None else "(none)"
        message = (f"Host header {shown} is not one this server answers "
                   f"({', '.join(self.allowed_hosts)}); open it by one of those names")
        response = JSONResponse({"error": message}, status_code=400,
                                headers={"Cache-Control": "no-store",
                                         "X-Content-Type-Options": "nosniff"})
        await response(scope, receive, send)
