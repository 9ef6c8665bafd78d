import asyncio
import hashlib
import io
import tarfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from retailmap.errors import UploadError
from retailmap.service.uploads import (
    MCAP_MAGIC,
    ChecksumMismatch,
    UploadTooLarge,
    check_checksum_header,
    receive,
    safe_extract,
)


async def _chunks(data: bytes, size: int = 7):
    for i in range(0, len(data), size):
        yield data[i : i + size]


def _receive(data: bytes, folder: Path, sha: str | None = None, limit: int = 10_000):
    return asyncio.run(receive(_chunks(data), folder, sha or hashlib.sha256(data).hexdigest(), limit))


def test_mcap_body_is_written_whole_with_its_digest(tmp_path):
    """An MCAP body arrives byte for byte, named run.mcap, with the digest the client sent."""
    data = MCAP_MAGIC + bytes(range(256)) * 3
    got = _receive(data, tmp_path / "job")
    assert got.kind == "mcap" and got.path.name == "run.mcap"
    assert got.path.read_bytes() == data and got.size == len(data)
    assert not (tmp_path / "job" / "upload.part").exists()


def test_oversized_body_is_refused_and_nothing_is_kept(tmp_path):
    """More bytes than the limit: UploadTooLarge, and the partial file is gone."""
    with pytest.raises(UploadTooLarge):
        _receive(MCAP_MAGIC + b"x" * 200, tmp_path / "job", limit=100)
    assert list((tmp_path / "job").iterdir()) == []


def test_wrong_checksum_is_refused_and_nothing_is_kept(tmp_path):
    """A body whose digest differs from the header: ChecksumMismatch, no file left."""
    with pytest.raises(ChecksumMismatch):
        _receive(MCAP_MAGIC + b"abc", tmp_path / "job", sha="0" * 64)
    assert list((tmp_path / "job").iterdir()) == []


def test_body_of_unknown_kind_is_refused(tmp_path):
    """Neither MCAP nor tar: refused."""
    with pytest.raises(UploadError, match="neither"):
        _receive(b"hello world, not a bag", tmp_path / "job")


@given(st.text(max_size=80))
def test_checksum_header_accepts_only_64_hex_digits(value):
    """The header parser takes exactly 64 hex digits (any case) and nothing else."""
    ok = len(value.strip()) == 64 and all(c in "0123456789abcdefABCDEF" for c in value.strip())
    if ok:
        assert check_checksum_header(value) == value.strip().lower()
    else:
        with pytest.raises(UploadError):
            check_checksum_header(value)


def _tar(members: list[tarfile.TarInfo], payloads: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w") as tar:
        for m in members:
            data = payloads.get(m.name)
            if data is not None:
                m.size = len(data)
            tar.addfile(m, io.BytesIO(data) if data is not None else None)
    return buf.getvalue()


def test_bundle_tar_unpacks_to_its_bundle_folder(tmp_path):
    """A tar of a bundle folder unpacks and the folder holding poses.csv is returned."""
    archive = tmp_path / "b.tar"
    archive.write_bytes(
        _tar(
            [tarfile.TarInfo("run1/poses.csv"), tarfile.TarInfo("run1/frames.csv")],
            {"run1/poses.csv": b"t,x,y,yaw\n", "run1/frames.csv": b"t\n"},
        )
    )
    got = safe_extract(archive, tmp_path / "out", 10_000)
    assert got == tmp_path / "out" / "run1" and (got / "poses.csv").read_bytes() == b"t,x,y,yaw\n"


@pytest.mark.parametrize("name", ["../evil.txt", "/etc/evil.txt", "run/../../evil.txt"])
def test_tar_member_leaving_the_folder_is_refused(tmp_path, name):
    """Members with absolute paths or .. are refused and nothing is written anywhere."""
    archive = tmp_path / "b.tar"
    archive.write_bytes(
        _tar([tarfile.TarInfo(name), tarfile.TarInfo("run/poses.csv")], {name: b"x", "run/poses.csv": b"p"})
    )
    with pytest.raises(UploadError, match="not a plain file"):
        safe_extract(archive, tmp_path / "out" / "inner", 10_000)
    assert not (tmp_path / "evil.txt").exists() and not (tmp_path / "out" / "inner").exists()


def test_tar_with_a_link_is_refused(tmp_path):
    """A symlink member could point outside: refused."""
    link = tarfile.TarInfo("run/poses.csv")
    link.type, link.linkname = tarfile.SYMTYPE, "/etc/passwd"
    archive = tmp_path / "b.tar"
    archive.write_bytes(_tar([link], {}))
    with pytest.raises(UploadError):
        safe_extract(archive, tmp_path / "out", 10_000)


def test_tar_bomb_is_refused(tmp_path):
    """More unpacked bytes than the bound: refused before extraction."""
    archive = tmp_path / "b.tar"
    archive.write_bytes(_tar([tarfile.TarInfo("run/poses.csv")], {"run/poses.csv": b"0" * 5000}))
    with pytest.raises(UploadError, match="limit"):
        safe_extract(archive, tmp_path / "out", 1000)


def test_tar_without_bundle_is_refused(tmp_path):
    """A tar with no poses.csv is no bundle."""
    archive = tmp_path / "b.tar"
    archive.write_bytes(_tar([tarfile.TarInfo("x/readme.txt")], {"x/readme.txt": b"hi"}))
    with pytest.raises(UploadError, match="no bundle"):
        safe_extract(archive, tmp_path / "out", 10_000)
