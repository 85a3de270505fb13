"""Print the README's table: Plug-in Gait's angles of the tree at the paper's figure frames.

Run: ``python scripts/angle_table.py``. The README's table is this script's
output (a test holds them equal), so the numbers are the code's, not typed.
"""

from __future__ import annotations

FIGURES = {"bending": (1, 67, 108), "lifting": (1, 26, 63, 108)}  # the paper's Fig. 9 and 10
COLUMNS = ("LElbowAngles", "RElbowAngles", "LShoulderAngles", "RShoulderAngles")


def table() -> str:
    from arms_animation.core.angles import animation_angles
    from arms_animation.core.pipeline import build

    lines = ["| motion | frame | left elbow flexion | right elbow flexion "
             "| left shoulder (flexion, abduction, rotation) | right shoulder (the same) |",
             "|---|---|---|---|---|---|"]
    for name, frames in FIGURES.items():
        angles = animation_angles(build(name))
        for frame in frames:
            elbows = [_degrees(angles[label][frame - 1, 0]) for label in COLUMNS[:2]]
            shoulders = ["(" + ", ".join(_degrees(v) for v in angles[label][frame - 1]) + ")"
                         for label in COLUMNS[2:]]
            lines.append(f"| {name} | {frame} | " + " | ".join(elbows + shoulders) + " |")
    return "\n".join(lines)


def _degrees(value: float) -> str:
    return f"{round(float(value), 1) + 0.0:.1f}"  # no "-0.0"


if __name__ == "__main__":
    print(table())
