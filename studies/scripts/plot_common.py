"""Helpers shared by the plot scripts of the studies: CSV rows, numbers that
may be empty, and figures written as the programs write every result file
(output.cc's AtomicFile): under a temporary name created with O_EXCL |
O_NOFOLLOW after removing whatever was planted there (a symbolic link is
removed, never followed), synced, then renamed into place."""
import csv
import math
import os
import shutil
import tempfile


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def write_file(path, write):
    """Calls write(f) with a new binary file, then syncs it and renames it to
    path; on an error the temporary is removed and the error raised."""
    tmp = path + ".partial"
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC,
                 0o644)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_via_private_dir(path, write):
    """For writers that need a file name (matplotlib's animations): write(name)
    writes into a directory only this process can enter, and the file is
    copied to path by write_file."""
    with tempfile.TemporaryDirectory(prefix="mobman-plot-") as d:
        name = os.path.join(d, os.path.basename(path))
        write(name)
        with open(name, "rb") as src:
            write_file(path, lambda f: shutil.copyfileobj(src, f))


def save(fig, path, dpi=100):
    fmt = os.path.splitext(path)[1][1:] or "png"
    write_file(path, lambda f: fig.savefig(f, format=fmt, dpi=dpi))
