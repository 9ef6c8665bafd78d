"""Receiving a robot's upload: streamed to disk, size-limited, checksummed, and unpacked safely.

The body of ``POST /api/stores/{store}/runs`` is an MCAP bag or a ``.tar`` of a bundle folder. It is written
chunk by chunk into the job's folder while its SHA-256 is computed, so memory stays flat whatever the size;
past the configured limit the request fails with 413, and a digest that differs from ``X-Checksum-Sha256``
fails with 422. Nothing is kept of a rejected upload.

A tar is unpacked only when every member is a regular file or folder whose path stays inside the target folder
(no absolute paths, no ``..``, no links, no devices), so a hostile archive cannot write elsewhere.
"""

from __future__ import annotations

import hashlib
import re
import shutil
import tarfile
from collections.abc import AsyncIterator
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from ..errors import UploadError

#: The first bytes of an MCAP file (the spec's magic: 0x89 "MCAP" "0" "\r\n").
MCAP_MAGIC = b"\x89MCAP0\r\n"

_HEX64 = re.compile(r"^[0-9a-fA-F]{64}$")


class UploadTooLarge(UploadError):
    """The body is larger than the service accepts."""


class ChecksumMismatch(UploadError):
    """The body's SHA-256 is not the one the client announced."""


@dataclass(frozen=True, slots=True)
class ReceivedUpload:
    """An upload written to disk: its path, size in bytes, SHA-256 and kind (``"mcap"`` or ``"tar"``)."""

    path: Path
    size: int
    sha256: str
    kind: str


def check_checksum_header(value: str | None) -> str:
    """The announced SHA-256 as lowercase hex; :class:`UploadError` if missing or not 64 hex digits."""
    if value is None or not _HEX64.match(value.strip()):
        raise UploadError("X-Checksum-Sha256 header missing or not 64 hexadecimal digits")
    return value.strip().lower()


async def receive(chunks: AsyncIterator[bytes], folder: Path, expected_sha256: str, max_bytes: int) -> ReceivedUpload:
    """Stream ``chunks`` into ``folder/upload.bin``, then verify size and checksum and name it by its kind.

    Raises
    ------
    UploadTooLarge
        When more than ``max_bytes`` arrive (the partial file is deleted).
    ChecksumMismatch
        When the digest differs from ``expected_sha256`` (the file is deleted).
    UploadError
        When the body is empty or neither an MCAP file nor a tar archive.
    """
    folder.mkdir(parents=True, exist_ok=True)
    part = folder / "upload.part"
    digest = hashlib.sha256()
    size = 0
    try:
        with part.open("wb") as fh:
            async for chunk in chunks:
                size += len(chunk)
                if size > max_bytes:
                    raise UploadTooLarge(f"upload larger than the limit of {max_bytes} bytes")
                digest.update(chunk)
                fh.write(chunk)
        if size == 0:
            raise UploadError("empty upload")
        if digest.hexdigest() != expected_sha256:
            raise ChecksumMismatch(f"checksum mismatch: body has sha256 {digest.hexdigest()}")
        kind = upload_kind(part)
    except BaseException:
        part.unlink(missing_ok=True)
        raise
    final = folder / ("run.mcap" if kind == "mcap" else "bundle.tar")
    part.rename(final)
    return ReceivedUpload(final, size, digest.hexdigest(), kind)


def upload_kind(path: Path) -> str:
    """``"mcap"`` or ``"tar"`` from the file's content; :class:`UploadError` for anything else."""
    with path.open("rb") as fh:
        head = fh.read(len(MCAP_MAGIC))
    if head == MCAP_MAGIC:
        return "mcap"
    if tarfile.is_tarfile(path):
        return "tar"
    raise UploadError("upload is neither an MCAP bag nor a tar archive of a bundle folder")


def safe_extract(archive: Path, target: Path, max_bytes: int) -> Path:
    """Unpack a bundle tar into ``target`` and return the bundle folder (the one holding ``poses.csv``).

    Raises
    ------
    UploadError
        On a member that is not a plain file or folder, a path leaving ``target``, more than ``max_bytes``
        unpacked, a damaged archive, or no bundle inside.
    """
    target.mkdir(parents=True, exist_ok=True)
    total = 0
    try:
        with tarfile.open(archive, "r:*") as tar:
            members = tar.getmembers()
            for m in members:
                rel = PurePosixPath(m.name)
                if rel.is_absolute() or ".." in rel.parts or not (m.isfile() or m.isdir()):
                    raise UploadError(f"tar member {m.name!r} is not a plain file inside the bundle")
                total += max(m.size, 0)
                if total > max_bytes:
                    raise UploadError(f"tar unpacks to more than the limit of {max_bytes} bytes")
            tar.extractall(target, members=members, filter="data")
    except (tarfile.TarError, OSError, EOFError) as exc:
        shutil.rmtree(target, ignore_errors=True)
        raise UploadError(f"damaged tar archive ({exc})") from None
    except UploadError:
        shutil.rmtree(target, ignore_errors=True)
        raise
    found = sorted(p.parent for p in target.rglob("poses.csv"))
    if not found:
        shutil.rmtree(target, ignore_errors=True)
        raise UploadError("the tar holds no bundle folder (no poses.csv)")
    return found[0]
