"""Which way is up in a lab: decided once per recording, then carried on its animation.

The order: a mapping file's ``up`` (the user said so), else the file's own
POINT:Y_SCREEN, else the direction the subject's trunk stands in (with a
warning), else the model's +Z (warned too). The fitted animation's ``screen``
holds the answer, and the C3D writer, the angles, the plots and Blender all
read it from there.
"""

from __future__ import annotations

import numpy as np

from .errors import ArmsAnimationError
from .skeleton import INDEX

AXES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")
MODEL_UP = "+Z"  # the model's own frame: X to its right, Y forward, Z up
MODEL_SCREEN = ("+X", MODEL_UP)  # POINT:X_SCREEN, Y_SCREEN of a file in the model's frame
_PLAIN = 0.7  # the trunk's median direction must lie this close to one lab axis


def axis(up: str) -> tuple[int, float]:
    """``"+Y"`` -> ``(1, +1.0)``: the index of the lab axis and its sign."""
    text = str(up).strip().upper()
    if text not in AXES:
        raise ArmsAnimationError(f"up axis {up!r} must be {', '.join(AXES[:-1])} or {AXES[-1]}"
                                 " (the lab's vertical)")
    return "XYZ".index(text[1]), -1.0 if text[0] == "-" else 1.0


def trunk_up(centres: np.ndarray) -> str | None:
    """The lab axis the trunk plainly stands along (``back`` to ``neck``, else the ankles to
    ``back``, median over frames), or None when the centres do not say."""
    centres = np.asarray(centres, dtype=float)
    trunk = centres[:, INDEX["neck"]] - centres[:, INDEX["back"]]
    if not np.isfinite(trunk).all(axis=1).any():
        ankles = (centres[:, INDEX["left_ankle"]] + centres[:, INDEX["right_ankle"]]) / 2
        trunk = centres[:, INDEX["back"]] - ankles
    trunk = trunk[np.isfinite(trunk).all(axis=1)]
    if not len(trunk):
        return None
    median = np.median(trunk, axis=0)
    length = np.linalg.norm(median)
    if length == 0:
        return None
    direction = median / length
    best = int(np.argmax(np.abs(direction)))
    if abs(direction[best]) <= _PLAIN:
        return None
    return ("+" if direction[best] > 0 else "-") + "XYZ"[best]


def decide(y_screen: str | None, mapping_up: str | None,
           centres: np.ndarray | None) -> tuple[str, tuple[str, ...]]:
    """The lab's vertical (one of :data:`AXES`) and the warnings that say how it was found.

    ``y_screen``: POINT:Y_SCREEN as the file gives it (None: absent);
    ``mapping_up``: a mapping file's ``up``; ``centres`` (frames, 15, 3) joint centres.
    """
    given = None if y_screen is None else y_screen.strip().upper()
    if given is not None and given not in AXES:
        given = None
    if mapping_up is not None:
        up = mapping_up.strip().upper()
        if given is None:
            return up, (f"the file has no POINT:Y_SCREEN; the mapping file's up = {up} is the"
                        " lab's vertical",)
        if given != up:
            return up, (f"the file says POINT:Y_SCREEN {y_screen}; the mapping file's up = {up}"
                        " is the lab's vertical",)
        return up, ()
    if given is not None:
        return given, ()
    found = None if centres is None else trunk_up(centres)
    if found is not None:
        return found, (f"the file has no POINT:Y_SCREEN: the lab's vertical is {found}, the"
                       " direction the trunk stands in",)
    return MODEL_UP, ("the file has no POINT:Y_SCREEN and the trunk does not show which way is"
                      f" up: {MODEL_UP} assumed",)


def screen(x_screen: str | None, up: str) -> tuple[str, str]:
    """POINT:X_SCREEN and Y_SCREEN for a file whose vertical is ``up``: the file's own X_SCREEN
    where it names another axis, else +X (+Y in a lab whose vertical is X)."""
    x = None if x_screen is None else x_screen.strip().upper()
    if x not in AXES or x[1] == up[1]:
        x = "+Y" if up[1] == "X" else "+X"
    return x, up
