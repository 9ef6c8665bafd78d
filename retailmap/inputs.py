"""Reading the user's files defensively: text, YAML, JSON and image headers, each with a stated size limit.

Every reader raises the :class:`~retailmap.errors.InputError` subclass its caller names (``error=``), with a
one-line message that names the file and the problem, instead of an ``OSError``, ``UnicodeDecodeError``,
``yaml.YAMLError`` or ``MemoryError`` traceback. YAML aliases are refused (an alias bomb, "billion laughs",
expands a 1 kB file into gigabytes); image sizes are read from the header before anything is decoded.

Limits (module constants, named in the messages):

- :data:`MAX_TEXT_BYTES`: a YAML / JSON / TOML / CSV document, 64 MB.
- :data:`MAX_MAP_CELLS`: a map image, 10^8 cells (a 500 m x 500 m store at 5 cm).
- :data:`MAX_IMAGE_PIXELS`: a template or query image, 50 megapixels (an 8000 x 6000 photo).
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path
from typing import Any

import yaml

from .errors import InputError

MAX_TEXT_BYTES = 64 * 1024 * 1024
MAX_MAP_CELLS = 100_000_000
MAX_IMAGE_PIXELS = 50_000_000


def _size(n: int) -> str:
    return f"{n / 1e6:.0f} MB" if n >= 1e6 else f"{n} bytes"


def read_bytes(path: str | Path, *, error: type[InputError] = InputError, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """Read a whole file of at most ``max_bytes``.

    Raises
    ------
    InputError
        (of class ``error``) if the path is missing, a folder, unreadable or too large.
    """
    p = Path(path)
    try:
        if p.is_dir():
            raise error(f"{p}: is a folder, expected a file")
        size = p.stat().st_size
        if size > max_bytes:
            raise error(f"{p}: {_size(size)}, more than the {_size(max_bytes)} a file of this kind may have")
        return p.read_bytes()
    except FileNotFoundError:
        raise error(f"{p}: not found") from None
    except OSError as exc:
        raise error(f"{p}: cannot read ({exc.strerror or exc})") from None


def read_text(path: str | Path, *, error: type[InputError] = InputError, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """Read a UTF-8 text file (a leading byte-order mark is dropped).

    Raises
    ------
    InputError
        (of class ``error``) as :func:`read_bytes`, or if the file is not UTF-8 (the byte offset is named).
    """
    raw = read_bytes(path, error=error, max_bytes=max_bytes)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.start})") from None


class _NoAliasLoader(yaml.SafeLoader):
    """A safe YAML loader that refuses aliases (``*name``), so a document cannot expand beyond its size."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
            raise yaml.composer.ComposerError(None, None, "YAML aliases (*name) are not accepted", mark)
        return super().compose_node(parent, index)


def load_yaml(path: str | Path, *, error: type[InputError] = InputError, max_bytes: int = 1_000_000) -> Any:
    """Parse a YAML file (at most ``max_bytes``, 1 MB by default) without aliases.

    Raises
    ------
    InputError
        (of class ``error``) on a read error, non-UTF-8 text, invalid YAML or an alias.
    """
    text = read_text(path, error=error, max_bytes=max_bytes)
    try:
        return yaml.load(text, Loader=_NoAliasLoader)
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML ({' '.join(str(exc).split())[:200]})") from None
    except RecursionError:
        raise error(f"{path}: YAML nested too deeply") from None


def load_json(path: str | Path, *, error: type[InputError] = InputError, max_bytes: int = MAX_TEXT_BYTES) -> Any:
    """Parse a JSON file; ``NaN`` / ``Infinity`` (not JSON) are refused.

    Raises
    ------
    InputError
        (of class ``error``) on a read error, non-UTF-8 text, invalid JSON or a non-finite number.
    """
    text = read_text(path, error=error, max_bytes=max_bytes)

    def bad_constant(name: str) -> Any:
        raise ValueError(f"{name} is not a JSON number")

    try:
        return json.loads(text, parse_constant=bad_constant)
    except (json.JSONDecodeError, ValueError) as exc:
        raise error(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise error(f"{path}: JSON nested too deeply") from None


def image_size(path: str | Path) -> tuple[int, int] | None:
    """``(width, height)`` from an image file's header (PNG, JPEG, PGM/PPM/PBM, BMP), or None if unknown.

    Reads at most 64 kB; nothing is decoded.
    """
    with Path(path).open("rb") as fh:
        head = fh.read(65536)
    if head[:8] == b"\x89PNG\r\n\x1a\n" and len(head) >= 24:
        w, h = struct.unpack(">II", head[16:24])
        return int(w), int(h)
    if head[:2] in (b"P1", b"P2", b"P3", b"P4", b"P5", b"P6"):
        return _pnm_size(head)
    if head[:2] == b"BM" and len(head) >= 26:
        w, h = struct.unpack("<ii", head[18:26])
        return abs(int(w)), abs(int(h))
    if head[:2] == b"\xff\xd8":
        return _jpeg_size(head)
    return None


def _pnm_size(head: bytes) -> tuple[int, int] | None:
    tokens: list[bytes] = []
    for line in head[2:].split(b"\n"):
        tokens.extend(line.split(b"#", 1)[0].split())
        if len(tokens) >= 2:
            break
    try:
        return int(tokens[0]), int(tokens[1])
    except (IndexError, ValueError):
        return None


def _jpeg_size(head: bytes) -> tuple[int, int] | None:
    i = 2
    while i + 9 < len(head):
        if head[i] != 0xFF:
            return None
        marker = head[i + 1]
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
            i += 2
            continue
        length = struct.unpack(">H", head[i + 2 : i + 4])[0]
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            h, w = struct.unpack(">HH", head[i + 5 : i + 9])
            return int(w), int(h)
        i += 2 + length
    return None


def check_image_pixels(
    path: str | Path, max_pixels: int, *, error: type[InputError] = InputError, what: str = "image"
) -> tuple[int, int] | None:
    """Refuse an image whose header claims more than ``max_pixels`` (or zero) pixels, before decoding it.

    Returns
    -------
    tuple of int or None
        ``(width, height)`` from the header, None if the format is not one :func:`image_size` knows.

    Raises
    ------
    InputError
        (of class ``error``) naming the file, its claimed size and the limit.
    """
    try:
        size = image_size(path)
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    if size is None:
        return None
    w, h = size
    if w <= 0 or h <= 0:
        raise error(f"{path}: {what} header claims {w} x {h} pixels")
    if w * h > max_pixels:
        raise error(f"{path}: {what} of {w} x {h} pixels is larger than the {max_pixels / 1e6:g} megapixel limit")
    return size


def finite_number(value: Any, key: str, where: str | Path, *, error: type[InputError] = InputError) -> float:
    """``value`` as a finite float (booleans refused); the message names ``where`` and ``key``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise error(f"{where}: '{key}' must be a number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise error(f"{where}: '{key}' must be finite, got {value!r}")
    return out
