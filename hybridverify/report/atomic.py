"""Write a report directory atomically: all or nothing, never half-overwritten.

The files are written into a fresh temporary directory beside the target, which then replaces
the target in two renames.  An interrupted run leaves the old report whole (or, at worst, the
old report under ``<target>.old-*`` for one instant between the renames, never a mixture).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path

from hybridverify.errors import InputError


def ensure_writable_parent(target: Path) -> None:
    """InputError unless the directory that will hold ``target`` exists or can be made."""
    parent = target.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output directory: {exc.strerror}",
                         file=str(target), hint="choose a writable --out directory") from None
    try:   # a real probe: os.access says yes to root even on read-only file systems
        fd, probe = tempfile.mkstemp(prefix=".hybridverify-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError:
        raise InputError("the output directory is not writable", file=str(parent),
                         hint="choose a writable --out directory") from None
    if target.exists() and not target.is_dir():
        raise InputError("the output path exists and is not a directory", file=str(target),
                         hint="choose another --out directory")


def write_directory(target: Path, files: Mapping[str, bytes | str],
                    marker: str | None = None) -> list[Path]:
    """Replace directory ``target`` with exactly ``files`` (relative name -> content).

    ``marker`` names a file that identifies whose report a directory is (for instance
    ``report.json`` with the problem name inside): an existing target that holds files but no
    marker is not ours, and is refused rather than overwritten.
    """
    target = Path(target)
    ensure_writable_parent(target)
    if target.is_dir() and marker is not None and any(target.iterdir()) \
            and not (target / marker).exists():
        raise InputError("the output directory holds files that are not a hybridverify report",
                         file=str(target), hint="choose an empty or new --out directory")
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.resolve().parent))
        os.chmod(tmp, 0o755)
    except OSError as exc:
        raise InputError(f"cannot write in the output directory: {exc.strerror}",
                         file=str(target.resolve().parent),
                         hint="choose a writable --out directory") from None
    try:
        written = []
        for name, content in files.items():
            path = tmp / name
            path.parent.mkdir(parents=True, exist_ok=True)
            mode = "wb" if isinstance(content, bytes) else "w"
            with open(path, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as fh:
                fh.write(content)
                fh.flush()
                os.fsync(fh.fileno())
            written.append(target / name)
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-",
                                        dir=target.resolve().parent))
            os.rmdir(old)
            os.rename(target, old)
        os.rename(tmp, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return written
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise InputError(f"cannot write the report: {exc.strerror}", file=str(target),
                         hint="choose a writable --out directory with free space") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
