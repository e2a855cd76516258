"""The pinned upstream sources: copy them from a local mirror or download the pinned
commit archives, then verify every file against the committed checksum manifest."""

from __future__ import annotations

import hashlib
import io
import logging
import shutil
import tarfile
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import atomic_dir, write_json

log = logging.getLogger(__name__)

MIRROR_ENV = "GUIDED_EXPLORATION_DATA"


@dataclass(frozen=True)
class Source:
    """One upstream git repository pinned at a commit."""

    name: str
    repository: str  # "owner/name" on the public git host
    commit: str

    @property
    def archive_url(self) -> str:
        return f"https://github.com/{self.repository}/archive/{self.commit}.tar.gz"


def sources_from_params(params: dict) -> list[Source]:
    return [Source(name, s["repository"], s["commit"]) for name, s in params.items()]


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_manifest(path: Path) -> dict[str, str]:
    """Read a ``sha256sum``-style manifest: ``<hex>  <relative path>`` per line."""
    if not path.is_file():
        raise DataError(path, "checksum manifest not found")
    expected: dict[str, str] = {}
    for row, line in enumerate(path.read_text().splitlines(), start=1):
        parts = line.split(maxsplit=1)
        if len(parts) != 2 or len(parts[0]) != 64:
            raise DataError(path, f"expected '<sha256>  <path>', got {line!r}", row)
        expected[parts[1].strip()] = parts[0]
    if not expected:
        raise DataError(path, "checksum manifest is empty")
    return expected


def _copy_from_mirror(source: Source, mirror: Path, files: list[str], dest: Path) -> int:
    root = mirror / source.name
    if not root.is_dir():
        raise DataError(root, f"mirror folder for source '{source.name}' does not exist")
    for rel in files:
        src = root / rel
        if not src.is_file():
            raise DataError(src, f"file of pinned commit {source.commit[:10]} missing from mirror")
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, target)
    present = {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}
    return len(present - set(files))


def _download(source: Source, files: list[str], dest: Path, timeout: float = 60.0) -> int:
    log.info("downloading %s", source.archive_url)
    try:
        with urllib.request.urlopen(source.archive_url, timeout=timeout) as response:
            payload = response.read()
    except OSError as exc:
        raise DataError(
            source.archive_url,
            f"download failed ({exc}); set {MIRROR_ENV} to a local mirror folder instead",
        ) from exc
    wanted = set(files)
    found: set[str] = set()
    skipped = 0
    with tarfile.open(fileobj=io.BytesIO(payload), mode="r:gz") as archive:
        for member in archive.getmembers():
            if not member.isfile():
                continue
            rel = member.name.split("/", 1)[1] if "/" in member.name else member.name
            if rel not in wanted:
                skipped += 1
                continue
            target = dest / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            with archive.extractfile(member) as data, open(target, "wb") as out:  # type: ignore[union-attr]
                shutil.copyfileobj(data, out)
            found.add(rel)
    missing = sorted(wanted - found)
    if missing:
        raise DataError(source.archive_url, f"{len(missing)} pinned files missing, e.g. {missing[0]}")
    return skipped


def fetch(sources: list[Source], manifests: Path, out: Path, mirror: Path | None = None) -> dict:
    """Materialise each source under ``out/<name>/`` (one folder each, written whole or
    not at all) with its ``out/<name>/manifest.json``.

    Returns per source the number of files fetched and of files skipped (present
    upstream or in the mirror but outside the pinned file list). The manifest itself
    does not depend on where the files came from."""
    if mirror is not None and not mirror.is_dir():
        raise DataError(mirror, f"mirror folder named by {MIRROR_ENV} does not exist")
    summary: dict = {}
    for source in sources:
        expected = read_manifest(manifests / f"{source.name}.sha256")
        files = sorted(expected)
        with atomic_dir(Path(out) / source.name) as dest:
            if mirror is not None:
                skipped = _copy_from_mirror(source, mirror, files, dest)
            else:
                skipped = _download(source, files, dest)
            for rel in files:
                got = sha256(dest / rel)
                if got != expected[rel]:
                    raise DataError(
                        f"{source.name}/{rel}",
                        f"checksum mismatch: expected {expected[rel][:12]}..., got {got[:12]}...",
                    )
            manifest = {
                "repository": source.repository,
                "commit": source.commit,
                "files": {rel: expected[rel] for rel in files},
            }
            write_json(manifest, dest / "manifest.json")
        summary[source.name] = {"n_files": len(files), "n_skipped": skipped}
    return summary
