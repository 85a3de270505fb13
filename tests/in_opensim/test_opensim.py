"""Our .trc, .mot and .osim read, replayed and refitted by OpenSim itself.

Runs in the environment that has the ``opensim`` package (``make test-opensim``);
skipped only where that package is missing.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

osim = pytest.importorskip("opensim", reason="the opensim package is not installed")

from folders import SAMPLES  # noqa: E402

from arms_animation.core.c3d import read_c3d  # noqa: E402
from arms_animation.core.fit import fit  # noqa: E402
from arms_animation.core.skeleton import LABELS  # noqa: E402
from arms_animation.core.writers.axes import lab_to_file  # noqa: E402
from arms_animation.core.writers.coordinates import axis_markers, coordinates  # noqa: E402

AXES = [name for name, _, _ in axis_markers()]
from arms_animation.core.writers.mot import write_mot  # noqa: E402
from arms_animation.core.writers.osim import write_osim  # noqa: E402
from arms_animation.core.writers.trc import axis_points, write_trc  # noqa: E402


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The fitted Plug-in Gait trial as .trc, .mot and .osim, and its joint centres."""
    folder = tmp_path_factory.mktemp("opensim")
    animation = fit(read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")).animation
    paths = {kind: folder / f"walk.{kind}" for kind in ("trc", "mot", "osim")}
    write_trc(paths["trc"], animation)
    write_mot(paths["mot"], animation)
    write_osim(paths["osim"], animation)
    centres = animation.positions @ lab_to_file(animation.screen).T  # the files' frame
    return animation, paths, centres


def _columns(table, names):
    return np.column_stack([table.getDependentColumn(n).to_numpy() for n in names])


def test_the_adapters_read_our_trc_and_mot(exported):
    animation, paths, centres = exported
    trc = osim.TimeSeriesTableVec3(str(paths["trc"]))
    assert list(trc.getColumnLabels()) == [*LABELS, *AXES]
    assert trc.getNumRows() == animation.frames
    assert trc.getTableMetaDataAsString("Units") == "mm"
    times = np.array(trc.getIndependentColumn())
    assert np.allclose(np.diff(times), 1 / animation.fps)
    flat = trc.flatten()
    xyz = np.stack([_columns(flat, [f"{label}_{i}" for i in (1, 2, 3)]) for label in LABELS], 1)
    assert np.abs(xyz / 1000 - centres).max() < 1e-6
    mot = osim.TimeSeriesTable(str(paths["mot"]))
    assert list(mot.getColumnLabels()) == [c.name for c in coordinates()]
    assert mot.getTableMetaDataAsString("inDegrees") == "yes"
    assert np.allclose(np.array(mot.getIndependentColumn()), times)


def test_replaying_the_mot_puts_the_markers_on_our_joint_centres(exported):
    animation, paths, centres = exported
    model = osim.Model(str(paths["osim"]))
    state = model.initSystem()
    assert model.getNumMarkers() == len(LABELS) + len(AXES) and model.getNumBodies() == len(LABELS)
    mot = osim.TimeSeriesTable(str(paths["mot"]))
    names = list(mot.getColumnLabels())
    values = _columns(mot, names)
    coordinate_set = model.getCoordinateSet()
    rotation = [coordinate_set.get(n).getMotionType() == 1 for n in names]  # 1: rotational
    values[:, rotation] = np.radians(values[:, rotation])
    markers = model.getMarkerSet()
    labels = [*LABELS, *AXES]
    placed = np.empty((animation.frames, len(labels), 3))
    for frame in range(animation.frames):
        for k, name in enumerate(names):
            coordinate_set.get(name).setValue(state, float(values[frame, k]), False)
        model.realizePosition(state)
        for j, label in enumerate(labels):
            placed[frame, j] = markers.get(label).getLocationInGround(state).to_numpy()
    wanted = np.concatenate((centres, axis_points(animation) @ lab_to_file(animation.screen).T),
                            axis=1)
    error = np.linalg.norm(placed - wanted, axis=2)
    assert error.max() < 1e-4, f"worst {error.max() * 1000:.4f} mm"


def test_inverse_kinematics_on_our_trc_refits_our_mot(exported, tmp_path):
    animation, paths, centres = exported
    model = osim.Model(str(paths["osim"]))
    tasks = osim.IKTaskSet()
    for label in [*LABELS, *AXES]:
        task = osim.IKMarkerTask()
        task.setName(label)
        task.setWeight(1.0)
        tasks.cloneAndAppend(task)
    tool = osim.InverseKinematicsTool()
    tool.setModel(model)
    tool.set_IKTaskSet(tasks)
    tool.setMarkerDataFileName(str(paths["trc"]))
    times = np.array(osim.TimeSeriesTableVec3(str(paths["trc"])).getIndependentColumn())
    tool.setStartTime(float(times[0]))
    tool.setEndTime(float(times[-1]))
    out = tmp_path / "ik.mot"
    tool.setOutputMotionFileName(str(out))
    tool.set_accuracy(1e-8)
    tool.set_report_errors(True)
    tool.setResultsDir(str(tmp_path))
    here = os.getcwd()
    os.chdir(tmp_path)  # the tool writes its logs where it runs
    try:
        assert tool.run()
    finally:
        os.chdir(here)
    ours = osim.TimeSeriesTable(str(paths["mot"]))
    theirs = osim.TimeSeriesTable(str(out))
    rotations = [c.name for c in coordinates() if c.kind == "rotation"]
    a, b = _columns(ours, rotations), _columns(theirs, rotations)
    difference = (a - b + 180.0) % 360.0 - 180.0
    rms = np.sqrt(np.mean(difference**2, axis=0))
    worst = rotations[int(np.argmax(rms))]
    assert rms.max() < 1.0, f"{worst}: {rms.max():.3f} deg RMS"
    moves = [c.name for c in coordinates() if c.kind == "translation"]
    assert np.abs(_columns(ours, moves) - _columns(theirs, moves)).max() < 1e-4
    # its marker errors: below our fit's own error against the recording, far below
    errors = osim.TimeSeriesTable(str(next(tmp_path.glob("*marker_errors*.sto"))))
    assert errors.getDependentColumn("marker_error_max").to_numpy().max() < 1e-4
