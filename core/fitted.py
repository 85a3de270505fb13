"""Our own C3D files (``fit``'s output, ``generate``'s) read back as motions, to render them.

Such a file holds the tree's 15 joint centres, and they fix all the animation
needs: the subject's offsets (the segment lengths the positions keep) and,
frame by frame, the articulations and the root, recovered by the closed form
the fit itself uses. Evaluated again, the motion puts every joint where the
file has it (to the file's float precision). Each frame is a key; a gap (a
frame the fit left out) is bridged by SLERP between the frames around it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import motion as motions
from .c3d import Recording, read_c3d
from .errors import ArmsAnimationError
from .fit import closed_form
from .skeleton import CHILDREN, INDEX, LABELS, NODES
from .subject import from_centres, stature


def load_motion(name_or_path: str | Path) -> motions.Motion:
    """A built-in name, a motion file, or a C3D file of ours (its joint centres) as a Motion."""
    path = motions.resolve(name_or_path)
    if not _is_c3d(path):
        return motions.load(path)
    recording = read_c3d(path)
    if not is_ours(recording):
        raise ArmsAnimationError(
            f"{path}: is a C3D recording without the tree's 15 joint centres ("
            f"{' '.join(LABELS)}), so neither a motion file nor a fitted file of ours (a "
            "recording of markers is fitted to the model first, with fit, and the fitted "
            "file rendered)")
    return from_recording(recording)


def is_ours(recording: Recording) -> bool:
    """Whether ``recording`` holds the tree's 15 joint centres as points (a file we wrote)."""
    return all(label in recording.labels
               and recording.types[recording.labels.index(label)] != "angle" for label in LABELS)


def from_recording(recording: Recording) -> motions.Motion:
    """The motion of a file of ours: the subject's offsets, an articulation key per frame, the
    root's path; joint-range overruns are reported, as a fit's are, never refused."""
    where = recording.path
    motions.check_frames(recording.frames, f"{where}: frames")
    centres = np.stack([recording.point(label) for label in LABELS], axis=1)
    subject = from_centres(centres)
    with np.errstate(invalid="ignore", divide="ignore"):  # a gap is NaN, left out below
        articulations, root = closed_form(centres, subject.offsets)
    known = np.isfinite(root).all(axis=1)
    if not known.any():
        raise ArmsAnimationError(f"{where}: no frame has the trunk's joint centres (BACK, LHJC, "
                                 "RHJC, NECK), so there is nothing to animate")
    numbers = np.arange(1, recording.frames + 1, dtype=float)
    tracks, unknown = {}, []
    for node in NODES:
        if not CHILDREN[node]:  # a leaf's turn moves no joint centre: the file cannot say it
            continue
        rotations = articulations[:, INDEX[node]]
        good = np.isfinite(rotations).all(axis=1)
        if good.any():
            tracks[node] = motions.Track(numbers[good], rotations[good])
        else:
            unknown.append(LABELS[INDEX[node]])
    warnings = () if not unknown else (
        f"{where}: {' '.join(unknown)}: no frame says how these joints turn (their joint "
        "centres are missing), so they stay at rest",)
    return motions.Motion(Path(where).stem, recording.rate, recording.frames, tracks,
                          stature(subject.offsets), source=where, offsets=subject.offsets,
                          root=motions.RootTrack(numbers[known], root[known]), limits="report",
                          warnings=warnings, first_frame=recording.first_frame,
                          screen=(recording.x_screen, recording.y_screen))


def _is_c3d(path: Path) -> bool:
    """By name, or by a C3D header (binary, its second byte 0x50) under another name."""
    if path.suffix.lower() == ".c3d":
        return True
    if not path.is_file():  # a folder, a pipe: the motion loader refuses it without reading
        return False
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError:
        return False  # the motion loader says what is wrong with it
    return head[1:2] == b"\x50" and b"\x00" in head
