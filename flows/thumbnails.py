"""Small pictures inline, for Prefect UI artifacts.

The UI runs in a browser that cannot reach the run folder (a relative ``candidates/7.png``
was a 404), so the ranking artifact carries each candidate's picture as a ``data:`` URI:
a thumbnail of 64 colours, so that eight of them keep the artifact to a few tens of kB.
"""

from __future__ import annotations

import base64
import io

THUMBNAIL_PX = 128


def thumbnail_data_uri(png: bytes, size_px: int = THUMBNAIL_PX) -> str:
    """A PNG picture as a ``data:image/png;base64,...`` URI at most ``size_px`` wide and
    high; empty when the bytes are no picture (the artifact then shows none)."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(io.BytesIO(png)) as picture:
            picture.thumbnail((size_px, size_px))
            # 64 colours: a shaded render keeps its look at a quarter of the bytes
            small = picture.convert("RGB").quantize(colors=64)
            out = io.BytesIO()
            small.save(out, format="PNG", optimize=True)
    except (UnidentifiedImageError, OSError, ValueError):
        return ""
    return "data:image/png;base64," + base64.b64encode(out.getvalue()).decode("ascii")
