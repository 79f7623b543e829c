"""Rerun recordings (``.rrd``) of a run: the two links moving in 2-D with the hinge's trail,
and time series of x, y, theta, alpha, torque and the Carreau factor on a timeline in seconds.

Everything time-varying is sent columnar (``send_columns``), once per entity. A default
blueprint is stored in the file, so opening it shows the scene beside the plots. Recordings
of one sweep share an application id, so the viewer opens them side by side.
Note: Rerun's 2-D views draw y downwards; the values logged are the lab coordinates.
"""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

if TYPE_CHECKING:  # the model (and JAX) only for annotations
    from ..model.simulation import Trajectory


TIMELINE = "time"  #: a duration timeline [s]
UM_PER_M = 1e6
SCENE = "swimmer_um"  #: 2-D scene in micrometres
LINKS, HINGE, TRAIL = f"{SCENE}/links", f"{SCENE}/hinge", f"{SCENE}/trail"
#: time-series entity -> trajectory column
SERIES = {
    "plots/hinge_position_m/x": "x_m",
    "plots/hinge_position_m/y": "y_m",
    "plots/angle_rad/theta": "theta_rad",
    "plots/angle_rad/alpha": "alpha_rad",
    "plots/torque_N_m": "torque_N_m",
    "plots/carreau_factor/min": "carreau_factor_min",
    "plots/carreau_factor/max": "carreau_factor_max",
}
ENTITIES = (LINKS, HINGE, TRAIL, *SERIES)


def blueprint() -> rrb.Blueprint:
    """Scene on the left; position, angles, torque and Carreau factor on the right."""
    trail_so_far = rrb.VisibleTimeRanges(
        timeline=TIMELINE,
        start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative(),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(name="Swimmer [um]", origin=SCENE,
                              overrides={f"/{TRAIL}": trail_so_far}),
            rrb.Grid(
                rrb.TimeSeriesView(name="Hinge position [m]", origin="plots/hinge_position_m"),
                rrb.TimeSeriesView(name="Angles [rad]", origin="plots/angle_rad"),
                rrb.TimeSeriesView(name="Torque [N m]", origin="plots/torque_N_m"),
                rrb.TimeSeriesView(name="Carreau factor [-]", origin="plots/carreau_factor"),
                grid_columns=2,
            ),
            column_shares=[1, 1],
        ),
        collapse_panels=True,
    )


def _link_strips_um(traj: Trajectory) -> np.ndarray:
    """(rows, N, 2, 2): per row, per link, its base point and its tip [um].

    From the trajectory's link pose columns (base point link_i_x_m, link_i_y_m and direction
    link_i_angle_rad, docs/chain.md), so no JAX call: an eager one would recompile for every
    new row count (every collided run), about 0.5 s each. Two links: both base points are
    the hinge, link 1 at theta + alpha/2, link 2 at theta - alpha/2."""
    c, g = traj.columns, traj.params.geometry
    strips = []
    for i, length in enumerate(g.per_link("length"), start=1):
        base = np.column_stack([c[f"link_{i}_x_m"], c[f"link_{i}_y_m"]])
        phi = c[f"link_{i}_angle_rad"]
        tip = base + length * np.column_stack([np.cos(phi), np.sin(phi)])
        strips.append(np.stack([base, tip], axis=1))
    return np.stack(strips, axis=1) * UM_PER_M


def _series(columns: dict) -> dict[str, str]:
    """Time-series entity -> column: SERIES for two links; every joint angle and torque for
    longer chains."""
    if "alpha_rad" in columns:
        return SERIES
    out = {k: v for k, v in SERIES.items() if v in columns}
    joints = sorted(name for name in columns if name.startswith("alpha_") and
                    name.endswith("_rad") and "dot" not in name)
    for name in joints:
        j = name.split("_")[1]
        out[f"plots/angle_rad/alpha_{j}"] = name
        out[f"plots/torque_N_m/joint_{j}"] = f"torque_{j}_N_m"
    return out


def _colours(count: int) -> list[list[int]]:
    """Link 1 red, the last link blue, the ones between graded."""
    return [[int(230 + (50 - 230) * u), int(80 + (120 - 80) * u), int(50 + (230 - 50) * u)]
            for u in np.linspace(0.0, 1.0, count)]


def _send(rec: rr.RecordingStream, traj: Trajectory) -> None:
    c = traj.columns
    n = c["time_s"].size
    # Rounded nanoseconds: duration= with float seconds truncates (0.35 s -> 349999999 ns).
    times = [rr.TimeColumn(TIMELINE, duration=np.round(c["time_s"] * 1e9).astype("timedelta64[ns]"))]

    def send(entity, columns):
        rr.send_columns(entity, indexes=times, columns=columns, recording=rec, strict=True)

    def style(entity, archetype):
        rec.log(entity, archetype, static=True, strict=True)

    strips = _link_strips_um(traj)
    links = strips.shape[1]
    style(LINKS, rr.LineStrips2D.from_fields(colors=_colours(links),
                                             labels=[f"link {i}" for i in range(1, links + 1)],
                                             radii=rr.Radius.ui_points(2.0)))
    send(LINKS, rr.LineStrips2D.columns(strips=strips.reshape(links * n, 2, 2))
         .partition(np.full(n, links)))
    hinge = np.column_stack([c["x_m"], c["y_m"]]) * UM_PER_M  # the base joint
    style(HINGE, rr.Points2D.from_fields(colors=[0, 0, 0], radii=rr.Radius.ui_points(4.0)))
    send(HINGE, rr.Points2D.columns(positions=hinge))
    # One segment per row, previous hinge to this one; the blueprint shows (-inf, cursor],
    # so the trail grows with the time cursor while storage stays linear in N.
    previous = np.vstack([hinge[:1], hinge[:-1]])
    style(TRAIL, rr.LineStrips2D.from_fields(colors=[120, 120, 120], radii=rr.Radius.ui_points(1.0)))
    send(TRAIL, rr.LineStrips2D.columns(strips=np.stack([previous, hinge], axis=1)))
    for entity, column in _series(c).items():
        style(entity, rr.SeriesLines(names=column))
        send(entity, rr.Scalars.columns(scalars=c[column]))


def write_recording(path: str | os.PathLike, traj: Trajectory, *, application_id: str,
                    recording_id: str) -> Path:
    """Write ``traj`` to ``path`` through a temporary file and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    rec = rr.RecordingStream(application_id=application_id, recording_id=recording_id)
    if not rec.is_enabled():  # RERUN=off in the environment makes save() a silent no-op
        raise RuntimeError("Rerun logging is disabled (RERUN=off); no recording written")
    try:
        rec.save(tmp, default_blueprint=blueprint())
        _send(rec, traj)
        rec.flush()
        rec.disconnect()  # closes the file sink and writes the footer
        if not rr.bindings.check_for_rrd_footer(tmp):
            raise RuntimeError(f"{tmp}: the recording was not completely written")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def sample_counts(path: str | os.PathLike) -> dict[str, int]:
    """Temporal rows per entity path of a recording (static styling left out)."""
    counts: Counter[str] = Counter()
    for chunk in rr.chunk.RrdReader(path).stream():
        if not chunk.is_static and not chunk.entity_path.startswith("/__"):
            counts[chunk.entity_path] += chunk.num_rows
    return dict(counts)


def recording_ids(path: str | os.PathLike) -> tuple[str, str]:
    """(application id, recording id) of a recording."""
    [store] = rr.chunk.RrdReader(path).recordings()
    return store.application_id, store.recording_id
