"""Rerun recordings of a case: the only import of rerun.

Particles are 2D points coloured by speed (viridis, 0 to the run's speed scale), the tank walls are
line strips, and the diagnostics are time series; everything is on the `frame` (output index) and
`sim_time` (simulated seconds) timelines. The default blueprint puts the 2D view beside the plots,
so `rerun particles.rrd` opens onto the flow. Each case writes its own file through its own
`RecordingStream` with a unique recording id, flushed and finalised at the end (several cases can
share one process under Hydra's basic launcher), to a temporary name renamed on success.
"""

import os
import uuid
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

PLOTTED = ("kinetic_energy", "potential_energy", "max_speed", "density_error_max", "front_position", "dt")


def _viridis(u: np.ndarray) -> np.ndarray:
    """RGB (M, 3) uint8 of values in [0, 1] through matplotlib's viridis."""
    from matplotlib import colormaps

    return (colormaps["viridis"](np.clip(u, 0.0, 1.0))[:, :3] * 255).astype(np.uint8)


class Recording:
    """An observer that logs every `stride`-th output of a case to `path` (.rrd)."""

    def __init__(self, path: Path, case, name: str, stride: int = 1, speed_scale: float = 1.0):
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        self.stride = max(1, int(stride))
        self.speed_scale = speed_scale
        self.radius = 0.5 * case.info["dx"]
        self.frames = 0
        self.calls = 0
        self.recording_id = str(uuid.uuid4())
        self.rec = rr.RecordingStream("sphsweep", recording_id=self.recording_id)
        plots = [rrb.TimeSeriesView(origin=f"/diagnostics/{k}", name=k) for k in PLOTTED]
        blueprint = rrb.Blueprint(
            rrb.Horizontal(
                rrb.Spatial2DView(origin="/", contents=["/particles", "/walls"], name=name),
                rrb.Vertical(*plots),
                column_shares=[3, 2],
            ),
            collapse_panels=True,
        )
        self.rec.save(self.tmp, default_blueprint=blueprint)
        walls = [np.asarray(seg, dtype=float) for seg in case.walls]
        if walls:
            self.rec.log("walls", rr.LineStrips2D(walls, colors=[[200, 200, 200]]), static=True)

    def log(self, k: int, t: float, state, diagnostics: dict) -> None:
        """Log output k (time t, s) if it falls on the stride."""
        self.calls += 1
        if k % self.stride:
            return
        f = state.fluid
        speed = np.sqrt((state.v[f] ** 2).sum(1))
        self.rec.set_time("frame", sequence=k)
        self.rec.set_time("sim_time", duration=float(t))
        self.rec.log("particles", rr.Points2D(state.x[f], radii=self.radius,
                                              colors=_viridis(speed / self.speed_scale)))
        for name in PLOTTED:
            if name in diagnostics and np.isfinite(diagnostics[name]):
                self.rec.log(f"diagnostics/{name}", rr.Scalars(float(diagnostics[name])))
        self.frames += 1

    def close(self, keep: bool = True) -> None:
        """Flush and finalise the file, check it, rename it into place (or remove it when keep is
        False).

        Rerun's writer reports no write error (a full disk, a file-size limit): the file is read
        back, and one that lacks any logged frame is removed and an OSError raised, so a case never
        counts a damaged recording as written (tests/pipeline/test_trust.py).
        """
        self.rec.flush()
        self.rec.disconnect()
        if not keep:
            self.tmp.unlink(missing_ok=True)
            return
        try:
            frames = len(particle_frames(self.tmp))
        except Exception as e:  # noqa: BLE001 - an unreadable file is a failed write
            frames, why = -1, f"{type(e).__name__}: {e}"
        else:
            why = ""
        if frames != self.frames:
            self.tmp.unlink(missing_ok=True)
            raise OSError(f"{self.path.name} is incomplete: {max(frames, 0)} of {self.frames} frames "
                          f"could be read back{' (' + why + ')' if why else ''}")
        os.replace(self.tmp, self.path)


def particle_frames(path: Path) -> list[tuple[int, int]]:
    """Read an .rrd back without a viewer: (frame, number of particles) for every logged frame.

    `rerun rrd verify` passes on an empty file, so the tests read the points themselves.
    """
    from rerun.chunk import RrdReader

    out = []
    for chunk in RrdReader(str(path)).store().stream():
        if str(chunk.entity_path) != "/particles":
            continue
        rb = chunk.to_record_batch()
        frames = rb.column("frame").to_pylist()
        positions = rb.column("Points2D:positions").to_pylist()
        out.extend((int(f), len(p)) for f, p in zip(frames, positions))
    return sorted(out)
