"""Child-process side of :func:`.c3d_reader.probe_c3d`: read one C3D with ezc3d.

Run as a script by file path (never imported by the package), so it has no
package imports: ``python -I c3d_probe.py FILE OUT.json SYS_PATH_JSON MEMORY LAYOUT_JSON``.
It caps its own address space first, reads the file with ezc3d, then writes
the per-point ranges over valid samples (from the data section, laid out as
the parent's structural check found it) to OUT as JSON.
Any failure exits non-zero with a one-line reason on stderr.
"""

import json
import sys


def _limit_memory(limit: int) -> None:
    try:
        import resource
    except ImportError:  # not POSIX: the parent's timeout still applies
        return
    for which in ("RLIMIT_AS", "RLIMIT_DATA"):
        if hasattr(resource, which):
            try:
                resource.setrlimit(getattr(resource, which), (limit, limit))
            except (ValueError, OSError):
                pass


def _raw_points(path: str, lay: dict):
    """(frames, points, 4) from the data section as the validated layout describes it.

    Read here rather than taken from ezc3d, which misplaces every frame of a
    file whose ANALOG:RATE is missing (it then ignores the analog samples).
    """
    import numpy as np

    n, pts, an = lay["frames"], lay["points"], lay["analog_values"]
    per_frame = 4 * pts + an
    endian = ">" if lay["processor"] == 86 else "<"
    with open(path, "rb") as fh:
        fh.seek(lay["data_start"])
        if lay["is_float"]:
            raw = np.fromfile(fh, dtype=np.uint8, count=n * per_frame * 4)
            if lay["processor"] == 85:  # DEC: swap 16-bit words, exponent bias 2 more
                vals = raw.reshape(-1, 4)[:, [2, 3, 0, 1]].copy().view("<f4")[:, 0] / 4.0
            else:
                vals = raw.view(endian + "f4")
        else:
            vals = np.fromfile(fh, dtype=endian + "i2", count=n * per_frame)
    vals = vals.astype(np.float64).reshape(n, per_frame)[:, : 4 * pts].reshape(n, pts, 4)
    if not lay["is_float"]:
        vals[:, :, :3] *= abs(lay["scale"])
    return vals


def summarise(path: str, lay: dict) -> dict:
    import ezc3d
    import numpy as np

    c = ezc3d.c3d(path)  # must be readable by the project's C3D library at all
    ezc3d_frames = int(np.asarray(c["data"]["points"]).shape[2])
    del c
    data = _raw_points(path, lay)
    xyz = np.transpose(data[:, :, :3], (2, 1, 0))  # (3, points, frames)
    valid = np.isfinite(xyz).all(axis=0) & (data[:, :, 3].T >= 0)
    lo = np.where(valid[None], xyz, np.inf).min(axis=2, initial=np.inf)
    hi = np.where(valid[None], xyz, -np.inf).max(axis=2, initial=-np.inf)
    counts = valid.sum(axis=1)
    ranges = [
        [lo[:, k].tolist(), hi[:, k].tolist()] if counts[k] else None
        for k in range(lay["points"])
    ]
    return {"ranges": ranges, "valid_counts": counts.tolist(), "ezc3d_frames": ezc3d_frames}


def main(argv: list) -> int:
    path, out, paths, limit = argv[1], argv[2], json.loads(argv[3]), int(argv[4])
    lay = json.loads(argv[5])
    _limit_memory(limit)
    sys.path[:0] = [p for p in paths if p not in sys.path]
    try:
        result = summarise(path, lay)
    except MemoryError:
        print("MemoryError: the reader ran out of its memory allowance", file=sys.stderr)
        return 3
    except Exception as exc:  # noqa: BLE001 - every failure is reported as one line
        msg = " ".join(str(exc).split()) or "no detail"
        print(f"{type(exc).__name__}: {msg}", file=sys.stderr)
        return 2
    with open(out, "w", encoding="utf-8") as fh:
        json.dump(result, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
