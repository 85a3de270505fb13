"""Fit the tree to a recording (docs/fitting.md): joint centres -> offsets -> articulations.

The closed form, every frame at once: the two rigid clusters (``back`` with
the hips and ``neck``; ``neck`` with the head and shoulders) by a least-squares
rigid fit of their templates (Horn's quaternion form of the Kabsch fit); each
hip and shoulder by the swing that aims its segment from the fitted joint at
the measured child and the twist that puts the grandchild in the hinge's
plane; knees and elbows as pure X hinges, signed; the leaves (ankles, wrists,
head) with Plug-in Gait's feet, hands and head where the markers give them
(:mod:`.leaves`). The result is an ordinary
``Animation`` with the root translation and a validity mask.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

import numpy as np

from . import limits
from . import quaternion as quat
from .angles import anatomy
from .c3d import Recording, read_c3d
from .coverage import coverage
from .errors import ArmsAnimationError
from .filters import fill_gaps as _fill_gaps
from .filters import lowpass as _lowpass
from .fit_options import FitOptions
from .fit_report import FitReport, OutOfRange, build_report
from .leaves import leaf_frames, turn_leaves
from .marker_sets import JointCentres, joint_centres
from .model import positions
from .pipeline import Animation
from .skeleton import CHILDREN, CLUSTERS, INDEX, LABELS, LIMBS, NODES, PARENTS
from .subject import Subject, from_centres, spread, stature
from .vectors import unit
from .vertical import MODEL_SCREEN
from .vertical import screen as screen_axes

X, Y = np.eye(3)[0], np.eye(3)[1]
STRAIGHT = np.radians(2.0)  # below this bend a limb's plane is undefined (measured best)
BENT = np.radians(20.0)  # above it the hinge's side is plain: sets the twist's reference
_NEWTON = 12  # steps from the bound: quadratic convergence, round-off long before 12
_STAND_IN = 0.01  # weight of the stand-in direction: it settles only what the points leave open
LIMB_JOINTS = tuple(n for limb in LIMBS for n in limb)  # the 12 of the error targets


@dataclass(frozen=True)
class FitResult:
    animation: Animation
    centres: JointCentres  # the measured joint centres
    report: FitReport
    angles: object = None  # plugin_gait.AnglePoints: the angle points to write; None: none

    @property
    def warnings(self) -> tuple[str, ...]:
        return self.report.warnings


def fit(source: str | os.PathLike | Recording, options: FitOptions | None = None) -> FitResult:
    """Fit a recording (a C3D path or a ``Recording``) as ``options`` say.

    The one entry of the command line, its batches and the add-on; the
    recording's events (foot strikes ...) go on with the fitted animation.
    """
    options = FitOptions() if options is None else options
    recording = _recording(source)
    static = None if options.static is None else _recording(options.static)
    trial = None if options.functional_trial is None else _recording(options.functional_trial)
    centres = joint_centres(recording, options.markers, options.marker_diameter,
                            hips=options.hips, functional_trial=trial)
    static_centres = None if static is None else joint_centres(
        static, options.markers, options.marker_diameter, hips=options.hips,
        functional_trial=trial if options.hips == "functional" else None)
    if static_centres is not None and static_centres.marker_set != centres.marker_set:
        centres = replace(centres, warnings=(*centres.warnings, (
            f"the static trial {static.path} gives the marker set {static_centres.marker_set}, "
            f"the recording {recording.path} {centres.marker_set}: the offsets taken from it may "
            "not fit this recording")))
    name, rate, first_frame, events = (recording.path, recording.rate, recording.first_frame,
                                       recording.events())
    screen = screen_axes(recording.x_screen, centres.vertical)
    leaves = leaf_frames(recording, options.measurements)  # small: a rotation a leaf a frame
    # Plug-in Gait's angles read the markers again; otherwise a file read here is let go
    # before the fit (its points are twice the file's size).
    markers = (recording, static) if options.angles or options.calibration else None
    del recording, static
    result = fit_centres(centres, rate, first_frame=first_frame, screen=screen, name=name,
                         static=static_centres, options=options)
    source_file = os.fspath(source) if isinstance(source, str | os.PathLike) else None
    result = replace(result, animation=replace(result.animation, events=events,
                                               source=source_file))
    result = _turn_leaves(result, *leaves)
    if markers is not None:
        from .plugin_gait.fit_angles import fitted_angles

        points, pig, said = fitted_angles(*markers, result.animation, options)
        report = replace(result.report, plugin_gait=pig,
                         warnings=(*result.report.warnings, *said))
        result = replace(result, report=report, angles=points)
    return result


def _turn_leaves(result: FitResult, frames: dict[str, np.ndarray],
                 why: dict[str, str]) -> FitResult:
    """The ankles, wrists and head turned with Plug-in Gait's feet, hands and head, where the
    recording's markers give them; the report says which leaves turned and from what."""
    animation = result.animation
    leaves = turn_leaves(animation.articulations, animation.offsets, frames, why)
    return replace(result, animation=replace(animation, articulations=leaves.articulations),
                   report=replace(result.report, leaves=leaves.fits))


def _recording(source) -> Recording:
    return source if isinstance(source, Recording) else read_c3d(os.fspath(source))


def fit_centres(centres, rate: float, *, first_frame: int = 1,
                screen: tuple[str, str] = MODEL_SCREEN, name: str = "recording", static=None,
                options: FitOptions | None = None) -> FitResult:
    """The fit of measured ``JointCentres`` (``positions`` (frames, 15, 3) m, ``forward``);
    ``static``: the standing trial's, for the offsets."""
    options = FitOptions() if options is None else options
    measured = np.asarray(centres.positions, dtype=float)
    forward = None if centres.forward is None else np.asarray(centres.forward, dtype=float)
    warnings = list(centres.warnings)
    work, filled = _fill_gaps(measured, options.fill_gaps)
    if forward is not None:
        forward = _fill_gaps(forward, options.fill_gaps)[0]
    if options.lowpass:
        work = _lowpass(work, options.lowpass, rate)
        if forward is not None:
            forward = unit(_lowpass(forward, options.lowpass, rate))
    subject = from_centres(work if static is None else static.positions)
    if static is not None:
        subject = Subject(subject.offsets, subject.lengths, spread(work, subject.lengths),
                          subject.warnings)
    warnings += subject.warnings
    # Segments rigid to round-off (a file we wrote, not a measurement): every limb plane holds.
    known = subject.spread[np.isfinite(subject.spread)]
    exact = bool(known.size) and bool(known.max() < RIGID)
    articulations, root = closed_form(work, subject.offsets, forward, exact=exact)
    if not np.isfinite(root).all(axis=1).any():
        raise _nothing_fitted(name, measured, centres.warnings)
    if options.refine:
        from .refine import refine as _refine

        articulations, root = _refine(articulations, root, work, subject.offsets)
    out_of_range = _out_of_range(articulations, rate, first_frame)
    if options.clamp:
        articulations = _clamp(articulations)
    fitted = positions(articulations, subject.offsets, root)
    valid = np.all(np.isfinite(fitted), axis=2)
    # A joint the recording never measured is the tree's guess, not a fit: left out (residual -1).
    never = ~np.isfinite(measured).all(axis=2).any(axis=0)
    valid[:, never] = False
    fitted[~valid] = np.nan
    if never.any() and valid.any():
        warnings.append(f"{' '.join(np.array(LABELS)[never])}: never measured in this recording, "
                        "so left out of the fitted file (residual -1)")
    # the warnings live in the report alone
    animation = Animation(str(name), float(rate), stature(subject.offsets), articulations, fitted,
                          subject.offsets, root=root, valid=valid,
                          first_frame=int(first_frame), screen=tuple(screen))
    measured_joints = coverage(measured)
    if measured_joints.warning():  # a thin fit says so, whatever its error
        warnings.insert(0, measured_joints.warning())
    report = build_report(measured, fitted, subject, centres, warnings, out_of_range, options,
                          filled, LIMB_JOINTS, measured_joints)
    return FitResult(animation, centres, report)


def closed_form(centres: np.ndarray, node_offsets: np.ndarray,
                forward: np.ndarray | None = None,
                exact: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Articulations ``(frames, 15, 4)`` (NaN where unknown) and the root ``(frames, 3)``.

    ``exact``: the centres carry no noise (a fitted file of ours read back), so each
    frame's own limb plane is kept wherever it is defined, and positions come back exactly.
    """
    frames = len(centres)
    art = quat.identity((frames, len(NODES)))
    back = [INDEX[n] for n in ("back", *CLUSTERS["back"])]
    q_back, root = rigid_fit(node_offsets[back], centres[:, back], centred=True)
    art[:, INDEX["back"]] = q_back
    neck_at = root + quat.rotate(q_back, node_offsets[INDEX["neck"]])
    g_neck = _neck_cluster(centres, node_offsets, q_back, neck_at, forward)
    art[:, INDEX["neck"]] = quat.multiply(quat.conjugate(q_back), g_neck)
    turns = {"back": q_back, "neck": g_neck}
    places = {"back": root, "neck": neck_at}
    for joint, child, grand in LIMBS:
        parent = PARENTS[INDEX[joint]]
        at = places[parent] + quat.rotate(turns[parent], node_offsets[INDEX[joint]])
        art[:, INDEX[joint]], art[:, INDEX[child]] = limb(
            turns[parent], at, centres[:, INDEX[child]], centres[:, INDEX[grand]],
            node_offsets[INDEX[child]], node_offsets[INDEX[grand]], _hinge_sign(child), exact)
    return art, root


def rigid_fit(template: np.ndarray, measured: np.ndarray, weights: np.ndarray | None = None,
              centred: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The rotation (and, ``centred``, translation) taking ``template`` ``(k, 3)`` (or
    ``(frames, k, 3)``) onto ``measured`` ``(frames, k, 3)`` in least squares, per frame.

    Horn's closed form (1987): the rotation is the eigenvector of the largest
    eigenvalue of a 4x4 matrix built from the cross-covariance, the same optimum
    as Kabsch's SVD. NaN points are left out; a frame with too few points is NaN.
    """
    template = np.broadcast_to(template, measured.shape)
    known = np.all(np.isfinite(measured), axis=-1) & np.all(np.isfinite(template), axis=-1)
    w = known.astype(float) if weights is None else np.where(known, weights, 0.0)
    m = np.where(known[..., None], measured, 0.0)
    t = np.where(known[..., None], template, 0.0)
    total = np.maximum(w.sum(axis=1), 1e-300)[:, None]
    if centred:
        ct = np.einsum("fk,fki->fi", w, t) / total
        cm = np.einsum("fk,fki->fi", w, m) / total
        t, m = t - ct[:, None], m - cm[:, None]
    s = (t * w[..., None]).transpose(0, 2, 1) @ m  # cross-covariance sum_k w t m^T
    (sxx, sxy, sxz), (syx, syy, syz), (szx, szy, szz) = np.moveaxis(s, (1, 2), (0, 1))
    n = np.empty((len(s), 4, 4))
    n[:, 0, 0], n[:, 1, 1] = sxx + syy + szz, sxx - syy - szz
    n[:, 2, 2], n[:, 3, 3] = syy - sxx - szz, szz - sxx - syy
    n[:, 0, 1] = n[:, 1, 0] = syz - szy
    n[:, 0, 2] = n[:, 2, 0] = szx - sxz
    n[:, 0, 3] = n[:, 3, 0] = sxy - syx
    n[:, 1, 2] = n[:, 2, 1] = sxy + syx
    n[:, 1, 3] = n[:, 3, 1] = szx + sxz
    n[:, 2, 3] = n[:, 3, 2] = syz + szy
    bound = 0.5 * np.sum(w * (np.sum(t * t, axis=2) + np.sum(m * m, axis=2)), axis=1)
    q = _largest_eigenvector(n, bound)
    q = np.where(q[:, :1] < 0, -q, q)
    enough = np.count_nonzero(w > 0, axis=1) >= (3 if centred else 2)
    q[~enough] = np.nan
    shift = cm - quat.rotate(q, ct) if centred else np.zeros((len(q), 3))
    return q, shift


def _largest_eigenvector(n: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """The unit eigenvector of the largest eigenvalue of symmetric traceless ``(f, 4, 4)``.

    Theobald's QCP idea (2005): Newton on the characteristic polynomial from an
    upper bound of the eigenvalue, then a column of the adjugate of N - lambda I
    (by Cayley-Hamilton); all elementwise, several times faster than ``eigh``'s
    LAPACK call per matrix, and equal to it to round-off.
    """
    n2 = n @ n
    p2 = np.einsum("fii->f", n2)
    p3 = np.einsum("fij,fji->f", n2, n)
    p4 = np.einsum("fij,fij->f", n2, n2)
    c2, c1, c0 = -p2 / 2, -p3 / 3, (p2 * p2 - 2 * p4) / 8
    lam = bound
    with np.errstate(invalid="ignore", divide="ignore"):
        for _ in range(_NEWTON):
            value = ((lam * lam + c2) * lam + c1) * lam + c0
            slope = (4 * lam * lam + 2 * c2) * lam + c1
            lam = lam - np.where(slope != 0, value / slope, 0.0)
        a = n - lam[:, None, None] * np.eye(4)
        a2 = a @ a
        a3 = a2 @ a
        t1, t2, t3 = (np.einsum("fii->f", x) for x in (a, a2, a3))
        e2, e3 = (t1 * t1 - t2) / 2, (t1**3 - 3 * t1 * t2 + 2 * t3) / 6
        adjugate = -(a3 - t1[:, None, None] * a2 + e2[:, None, None] * a
                     - e3[:, None, None] * np.eye(4))
        column = np.argmax(np.einsum("fij,fij->fj", adjugate, adjugate), axis=1)
        q = np.take_along_axis(adjugate, column[:, None, None], 2)[..., 0]
        return q / np.linalg.norm(q, axis=1, keepdims=True)


def _neck_cluster(centres, node_offsets, q_back, neck_at, forward) -> np.ndarray:
    """The neck cluster's global rotation about the fitted ``neck``.

    Where the head (or a shoulder) is missing, a forward direction stands in
    for it: the thorax markers' where they exist, else ``back``'s forward, each
    against its average direction in the cluster's frame over the whole frames.
    """
    members = [INDEX[n] for n in CLUSTERS["neck"]]
    template = node_offsets[members]
    relative = centres[:, members] - neck_at[:, None]
    g = rigid_fit(template, relative)[0]
    partial = ~np.all(np.isfinite(relative), axis=(1, 2)) & np.isfinite(neck_at).all(axis=1)
    if not partial.any():
        return g
    whole = np.isfinite(g).all(axis=1) & ~partial
    scale = np.linalg.norm(template[0])
    back_forward = quat.rotate(q_back, Y)
    sources = [back_forward] if forward is None else [forward, back_forward]
    stand_in = np.full((len(g), 3), np.nan)
    stand_template = np.full((len(g), 3), np.nan)
    for source in reversed(sources):  # the thorax markers, where they exist, win
        local = quat.rotate(quat.conjugate(g[whole]), source[whole])
        local = local[np.isfinite(local).all(axis=1)]
        if not len(local):  # no whole cluster: the source's mean in back's frame (no mean
            local = quat.rotate(quat.conjugate(q_back), source)  # spine flexion), not level
            local = local[np.isfinite(local).all(axis=1)]
        typical = unit(np.median(local, axis=0)) if len(local) else Y
        usable = partial & np.isfinite(source).all(axis=1)
        stand_in[usable] = source[usable]
        stand_template[usable] = typical
    rows = np.flatnonzero(partial)
    points = np.concatenate((relative[rows], scale * stand_in[rows, None]), axis=1)
    templates = np.concatenate((np.broadcast_to(template, (len(rows), 3, 3)),
                                scale * stand_template[rows, None]), axis=1)
    weights = np.concatenate((np.ones((len(rows), 3)), np.full((len(rows), 1), _STAND_IN)), 1)
    g[rows] = rigid_fit(templates, points, weights)[0]
    return g


TWIST_WINDOW = 3  # frames: the Gaussian's sigma over which a limb's twist is averaged
TWIST_SUPPORT = np.sin(np.radians(4.0)) ** 2  # a neighbourhood bent less is interpolated
SURE = np.radians(12.0)  # bent this much, a limb's own plane holds against a few mm of noise
# Centres without noise (float32 millimetres of a file of ours) define the plane from here on.
EXACT_STRAIGHT = np.radians(0.01)
RIGID = 1e-5  # m: segments this rigid (RMS) are joint centres without noise, not a measurement


def limb(parent_turn, joint, child, grand, child_offset, grand_offset, sign, exact=False):
    """A ball joint (hip, shoulder) and its hinge (knee, elbow), every frame at once.

    The swing aims the segment from the fitted ``joint`` at the measured
    ``child``; the twist turns the hinge's X axis normal to the plane of joint,
    child and ``grand``. That plane is only as sure as the limb is bent: the
    frame's own below ``SURE`` of bend gives way to a weighted circular mean
    over a few neighbouring frames (weight sin^2 of the bend, none below
    ``STRAIGHT``, see ``steady_twist``), so a nearly straight limb takes its
    twist from the bent frames around it instead of from a plane its noise
    tips over. Of the two normals, the one that bends
    the hinge forward (``sign``) is taken where the limb is clearly bent,
    elsewhere the one nearer to the last clearly bent frame's: so a knee
    straightened a few degrees past zero reads as negative flexion, not as a
    half-turn of the hip. ``exact`` (noise-free centres): the frame's own plane wherever
    it is defined at all (``EXACT_STRAIGHT``), carried from the previous such frame below.
    """
    rest, rest2 = unit(child_offset), unit(grand_offset)
    inverse = quat.conjugate(parent_turn)
    aim = unit(quat.rotate(inverse, child - joint))
    swing = quat.arc(rest, aim)
    child_at = joint + np.linalg.norm(child_offset) * quat.rotate(parent_turn, aim)
    onward = quat.rotate(inverse, grand - child_at)
    normal = np.cross(aim, onward)
    bend = np.arctan2(np.linalg.norm(normal, axis=1), np.sum(aim * onward, axis=1))
    axis = sign * normal / np.maximum(np.linalg.norm(normal, axis=1), 1e-300)[:, None]
    x = quat.rotate(swing, X)
    twist = np.arctan2(np.sum(np.cross(x, axis) * aim, axis=1), np.sum(x * axis, axis=1))
    with np.errstate(invalid="ignore"):
        bent = bend >= BENT
    reference = carry(twist, bent)
    flip = np.abs(np.angle(np.exp(1j * (twist - reference)))) > np.pi / 2
    twist = np.where(flip, twist + np.pi, twist)
    with np.errstate(invalid="ignore"):
        twist = carry(twist, bend >= EXACT_STRAIGHT) if exact else steady_twist(twist, bend)
    q = quat.multiply(quat.from_axis_angle(aim, twist), swing)
    local = quat.rotate(quat.conjugate(q), onward)
    flexion = np.arctan2(local @ np.cross(X, rest2), local @ rest2)
    return q, quat.from_axis_angle(X, flexion)


def steady_twist(twist: np.ndarray, bend: np.ndarray) -> np.ndarray:
    """A frame's own twist where its limb is bent ``SURE`` or more; below, blended into the
    circular mean over a Gaussian window of ``TWIST_WINDOW`` frames, each frame weighted by
    how well its bend defines the plane (sin^2, capped at 90 degrees; 0 below ``STRAIGHT``
    or unmeasured), entirely that mean at ``STRAIGHT``. Frames with no weighted frame near
    them take it interpolated between the nearest ones (held at the ends), 0 with none."""
    with np.errstate(invalid="ignore"):
        weight = np.where(bend >= STRAIGHT, np.sin(np.minimum(bend, np.pi / 2)) ** 2, 0.0)
    weight = np.where(np.isfinite(twist), weight, 0.0)
    turns = weight * np.exp(1j * np.where(np.isfinite(twist), twist, 0.0))
    taps = np.arange(-3 * TWIST_WINDOW, 3 * TWIST_WINDOW + 1)
    kernel = np.exp(-0.5 * (taps / TWIST_WINDOW) ** 2)
    kernel /= kernel.sum()
    support = _window(weight, kernel)
    known = support > TWIST_SUPPORT
    if not known.any():
        return np.zeros_like(twist)
    mean = np.unwrap(np.angle(_window(turns, kernel)[known]))
    frames = np.arange(len(twist))
    steady = np.interp(frames, frames[known], mean)
    with np.errstate(invalid="ignore"):  # its own plane wins as the limb bends (all from SURE)
        own = np.clip((bend - STRAIGHT) / (SURE - STRAIGHT), 0.0, 1.0)
    own = np.where(np.isfinite(twist) & np.isfinite(own), own, 0.0)
    return np.angle(own * np.exp(1j * np.where(own > 0, twist, 0.0))
                    + (1 - own) * np.exp(1j * steady))


def _window(values: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """``values`` convolved with the odd-length ``kernel``, zero beyond the ends, same length
    (``np.convolve``'s "same" would return the kernel's length for a shorter recording)."""
    half = len(kernel) // 2
    return np.convolve(np.pad(values, half), kernel, "valid")


def carry(values: np.ndarray, good: np.ndarray, default: float = 0.0) -> np.ndarray:
    """Each frame's value from the latest good frame at or before it (the first good one
    before that); ``default`` everywhere when no frame is good."""
    if not good.any():
        return np.full_like(values, default)
    index = np.where(good, np.arange(len(good)), -1)
    index = np.maximum.accumulate(index)
    index[index < 0] = np.argmax(good)
    return values[index]


def _hinge_sign(hinge: str) -> float:
    """+1 where positive rotation about X is flexion (elbow), -1 where it is extension (knee)."""
    kind = anatomy(hinge)
    return float(np.sign(np.cross(X, kind.rest) @ np.array(kind.front, dtype=float)))


def _out_of_range(articulations, rate, first_frame) -> dict[str, OutOfRange]:
    """Per joint: how many frames leave the textbook range, and the first of them, in words."""
    found = {}
    for i, node in enumerate(NODES):
        if limits.joint_range(node) is None or not CHILDREN[node]:
            continue
        rows = np.flatnonzero(np.isfinite(articulations[:, i]).all(axis=1))
        out = limits.outside(node, articulations[rows, i], limits.FIT_TOLERANCE)
        bad = rows[out] if len(rows) else rows
        if len(bad):
            words = limits.violations(node, articulations[bad[:1], i], limits.FIT_TOLERANCE)[0]
            found[node] = OutOfRange(int(len(bad)), int(bad[0]) + first_frame, words)
    return found


def _clamp(articulations: np.ndarray) -> np.ndarray:
    out = articulations.copy()
    for i, node in enumerate(NODES):
        rows = np.flatnonzero(np.isfinite(out[:, i]).all(axis=1))
        if limits.joint_range(node) is not None and len(rows):
            out[rows, i] = limits.clamp(node, out[rows, i])
    return out


TRUNK_LABELS = ("BACK", "LHJC", "RHJC", "NECK")


def _nothing_fitted(name: str, measured: np.ndarray, said=()) -> ArmsAnimationError:
    """The refusal of a recording with no frame of the trunk the fit starts from, saying why."""
    trunk = measured[:, [INDEX[node] for node in ("back", "left_hip", "right_hip", "neck")]]
    whole = np.isfinite(trunk).all(axis=(1, 2))
    apart = np.linalg.norm(trunk[whole] - trunk[whole, :1], axis=2) > 1e-9
    if whole.any() and not apart.any():
        return ArmsAnimationError(
            f"{name}: no frame could be fitted: the trunk's joint centres (BACK, LHJC, RHJC, "
            "NECK) are at one point in every frame (markers all at the origin: gaps written "
            "as zeros?)")
    why = [w for w in said if any(w.startswith(f"{label}:") for label in TRUNK_LABELS)]
    return ArmsAnimationError(
        f"{name}: no frame could be fitted: none has three of the trunk's joint centres (BACK, "
        f"LHJC, RHJC, NECK) that the fit starts from; the marker set gave {_given(measured)}"
        + "".join(f"; {w}" for w in why), option="markers")  # the warnings a refusal would lose


def _given(measured: np.ndarray) -> str:
    given = [LABELS[i] for i in range(len(LABELS)) if np.isfinite(measured[:, i]).all(axis=1).any()]
    return ", ".join(given) if given else "none of the 15"
