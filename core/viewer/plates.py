"""Force plates from FORCE_PLATFORM and the analog channels: outline, force, centre of pressure.

Types 1 to 4 of the C3D format (the C3D User Guide, c3d.org; Kistler's and
AMTI's manuals for the sums): type 1 gives Fx Fy Fz, the centre of pressure
and Mz; type 2 Fx Fy Fz Mx My Mz about the sensor's origin; type 3 Kistler's
eight channels (Fx12 Fx34 Fy14 Fy23 Fz1..Fz4, sensors at ±a, ±b of ORIGIN);
type 4 is type 2 through the plate's 6 x 6 CAL_MATRIX. Other types are
outlined without a force, with a warning.

The plate's axes come from CORNERS (corner 1 in the plate's +x +y quadrant,
2 in -x +y, 3 in -x -y, 4 in +x -y); ORIGIN is the sensor's origin seen from
the centre of the working surface, in the plate's axes. The force drawn is
the ground's reaction on the subject, in the lab's axes. Makers differ in the
sign their channels carry (Vicon's AMTI files give the reaction, Kistler's the
action on the plate); the ground can push but never pull, so a plate whose
loaded force points down along the lab's vertical is read as the action and
turned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SUPPORTED_TYPES = (1, 2, 3, 4)
CHANNELS = {1: 6, 2: 6, 3: 8, 4: 6}
LOADED_N = 10.0  # below this vertical force the centre of pressure is noise: not drawn
_METRES = {"mm": 0.001, "cm": 0.01, "m": 1.0}
_MOMENT_TO_NM = {"nmm": 0.001, "n.mm": 0.001, "n mm": 0.001, "nm": 1.0, "n.m": 1.0, "n m": 1.0}


@dataclass(frozen=True)
class ForcePlate:
    """One plate: ``corners`` (4, 3) m; per frame ``force`` (frames, 3) N and ``cop`` (frames, 3)
    m in the lab's axes, NaN where the plate carries no load or has no force."""

    number: int
    plate_type: int
    corners: np.ndarray
    force: np.ndarray
    cop: np.ndarray


def force_plates(recording, up: np.ndarray, warnings: list[str]) -> tuple[ForcePlate, ...]:
    """The recording's plates (none when FORCE_PLATFORM is absent or says none are used);
    ``up``: the lab's vertical, a unit vector."""
    used = _ints(recording.parameter("FORCE_PLATFORM", "USED"))
    count = int(used[0]) if used.size else 0
    if count <= 0:
        return ()
    corners = _floats(recording.parameter("FORCE_PLATFORM", "CORNERS"))
    if corners.size < 12 * count:
        warnings.append(f"FORCE_PLATFORM:USED is {count} but CORNERS holds "
                        f"{corners.size // 12} plate(s): those are drawn")
        count = corners.size // 12
    types = _ints(recording.parameter("FORCE_PLATFORM", "TYPE"))
    scale = _METRES.get(recording.point_units, 0.001)
    plates = []
    for k in range(count):
        plate_type = int(types[k]) if k < types.size else 0
        box = corners[12 * k : 12 * k + 12].reshape(4, 3) * scale
        force, cop = _loads(recording, k, count, plate_type, box, up, warnings)
        plates.append(ForcePlate(k + 1, plate_type, box, force, cop))
    return tuple(plates)


def _loads(recording, k: int, count: int, plate_type: int, box: np.ndarray, up: np.ndarray,
           warnings: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Plate ``k``'s force and centre of pressure per frame; NaN when they cannot be read."""
    nothing = np.full((recording.frames, 3), np.nan), np.full((recording.frames, 3), np.nan)
    if plate_type not in SUPPORTED_TYPES:
        warnings.append(f"force plate {k + 1} is of type {plate_type}: outlined, no force "
                        f"(types {', '.join(map(str, SUPPORTED_TYPES))} are read)")
        return nothing
    wanted = CHANNELS[plate_type]
    channels = _ints(recording.parameter("FORCE_PLATFORM", "CHANNEL"))
    row = channels.size // count  # CHANNEL is (longest plate, plates), padded
    numbers = channels[row * k : row * k + wanted] if row >= wanted else channels[:0]
    per_frame = _per_frame(recording)
    if numbers.size != wanted or per_frame is None or numbers.min() < 1 or \
            numbers.max() > per_frame.shape[1]:
        warnings.append(f"force plate {k + 1}: FORCE_PLATFORM:CHANNEL does not name "
                        f"{wanted} analog channels of the file: outlined, no force")
        return nothing
    origins = _floats(recording.parameter("FORCE_PLATFORM", "ORIGIN"))
    origin = origins[3 * k : 3 * k + 3] if origins.size >= 3 * k + 3 else np.zeros(3)
    scale = _METRES.get(recording.point_units, 0.001)
    values = _zeroed(recording, per_frame[:, numbers - 1])
    force, cop = _wrench(recording, plate_type, values, origin * scale, box, k, numbers - 1)
    loaded = ~np.isnan(force[:, 0])
    if loaded.any() and float(np.mean(force[loaded] @ up)) < 0:
        force = -force  # the action on the plate: its reaction is what the subject feels
    return force, cop


def plate_axes(corners: np.ndarray) -> np.ndarray:
    """(3, 3) columns: the plate's x, y, z in the lab, from its four corners."""
    x = corners[0] - corners[1]
    y = corners[0] - corners[3]
    z = np.cross(x, y)
    y = np.cross(z, x)
    return np.stack([v / (np.linalg.norm(v) or 1.0) for v in (x, y, z)], axis=1)


def _wrench(recording, plate_type, values, origin, box, k, columns):
    """Force (N) and centre of pressure (m) in the lab, per frame, for one plate."""
    axes = plate_axes(box)
    centre = box.mean(axis=0)
    moment = _moment_factor(recording, columns)
    if plate_type == 1:
        f = values[:, 0:3]
        cop_plate = np.column_stack([values[:, 3], values[:, 4],
                                     np.zeros(len(values))]) * _METRES.get(
            recording.point_units, 0.001)
        cop_plate = cop_plate + np.array([origin[0], origin[1], 0.0])
    else:
        if plate_type == 3:
            f, m = _kistler(values, origin)
            height = origin[2]  # the surface seen from the sensors' plane
            shift = np.zeros(3)
        else:
            if plate_type == 4:
                values = values @ _calibration(recording, k).T
            f, m = values[:, 0:3], values[:, 3:6] * moment
            height = -origin[2]
            shift = np.array([origin[0], origin[1], 0.0])
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (height * f[:, 0] - m[:, 1]) / f[:, 2]
            y = (m[:, 0] + height * f[:, 1]) / f[:, 2]
        cop_plate = np.column_stack([x, y, np.zeros(len(x))]) + shift
    with np.errstate(invalid="ignore"):
        force = f @ axes.T
        cop = centre + cop_plate @ axes.T
    unloaded = ~(np.abs(f[:, 2]) > LOADED_N)
    force[unloaded] = np.nan
    cop[unloaded] = np.nan
    return force, cop


def _kistler(values: np.ndarray, origin: np.ndarray):
    """Forces (N) and moments (N m) about the plate's centre in the sensors' plane."""
    a, b = origin[0], origin[1]
    fx12, fx34, fy14, fy23, fz1, fz2, fz3, fz4 = values.T
    f = np.column_stack([fx12 + fx34, fy14 + fy23, fz1 + fz2 + fz3 + fz4])
    m = np.column_stack([b * (fz1 + fz2 - fz3 - fz4), a * (-fz1 + fz2 + fz3 - fz4),
                         b * (fx34 - fx12) + a * (fy14 - fy23)])
    return f, m


def _calibration(recording, k: int) -> np.ndarray:
    matrix = _floats(recording.parameter("FORCE_PLATFORM", "CAL_MATRIX"))
    if matrix.size < 36 * (k + 1):
        return np.eye(6)
    return matrix[36 * k : 36 * k + 36].reshape(6, 6, order="F")


def _moment_factor(recording, columns) -> float:
    """Moments to N m: from the moment channels' unit (Nmm is the usual), else the point unit."""
    units = [recording.analog_units[c].strip().lower() for c in columns[3:6]
             if c < len(recording.analog_units)]
    for unit in units:
        if unit in _MOMENT_TO_NM:
            return _MOMENT_TO_NM[unit]
    return _METRES.get(recording.point_units, 0.001)


def _per_frame(recording) -> np.ndarray | None:
    """The analog channels averaged over each frame's samples: (frames, channels)."""
    analog = recording.analog
    if analog.size == 0 or recording.frames == 0:
        return None
    per = analog.shape[0] // recording.frames
    return analog[: per * recording.frames].reshape(recording.frames, per, -1).mean(axis=1)


def _zeroed(recording, values: np.ndarray) -> np.ndarray:
    """FORCE_PLATFORM:ZERO's frames (first, last; 1-based) averaged and taken off, when set."""
    zero = _ints(recording.parameter("FORCE_PLATFORM", "ZERO"))
    if zero.size < 2 or zero[0] < 1 or zero[1] < zero[0]:
        return values
    start = int(zero[0]) - recording.first_frame
    stop = int(zero[1]) - recording.first_frame + 1
    start, stop = max(start, 0), min(stop, len(values))
    if stop <= start:
        return values
    return values - np.nanmean(values[start:stop], axis=0)


def _floats(value) -> np.ndarray:
    if value is None or isinstance(value, list):
        return np.zeros(0)
    return np.asarray(value, dtype=float).ravel(order="F")


def _ints(value) -> np.ndarray:
    return np.round(_floats(value)).astype(int)
