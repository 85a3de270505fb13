"""ISB/CAST-style upper-limb labels (``ASISr``, ``STER``, ``EPICl``, ``STYLr`` ...), as Vicon
upper-limb sessions name them: the side of a one-arm session's landmarks.

The pelvis's labels carry their side as a last letter (``ASISr``, ``PSISl``);
an arm's landmarks carry it as ``R_``/``L_`` before the name or ``_R``/``_L``
after it (``R_EPICl``, ``EPICl_L``: aliases in ``marker_sets``), or not at all
in a one-arm session, where the side is the side of the iliac spine the
acromion is nearer to (median over frames). ``EPICl``/``EPICm`` are the
lateral and medial humeral epicondyles, ``STYLr``/``STYLu`` the radial and
ulnar styloids (Wu et al. 2005, ISB recommendations for the upper limb).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

ARM = ("ACRO_TIP", "EPICL", "EPICM", "STYLR", "STYLU")  # label keys (upper case)


def unsided_arm(points: Mapping[str, np.ndarray]) -> str | None:
    """The side ("L" or "R") of a one-arm session's unsided landmarks, from which iliac spine
    (``ASISL``, ``ASISR``) the acromion (``ACRO_TIP``) is nearer to; None where they do not
    tell (a label or its samples missing)."""
    acromion = points.get("ACRO_TIP")
    left, right = points.get("ASISL"), points.get("ASISR")
    if acromion is None or left is None or right is None:
        return None
    to_left = np.linalg.norm(acromion - left, axis=-1)
    to_right = np.linalg.norm(acromion - right, axis=-1)
    both = np.isfinite(to_left) & np.isfinite(to_right)
    if not both.any():
        return None
    return "L" if np.median(to_left[both] - to_right[both]) < 0 else "R"
