"""Rerun recordings of a case: the only import of rerun.

What `rerun particles.rrd` opens onto (the default blueprint): the flow beside one plot per
diagnostic the scene has, each titled with its units. Rerun's 2D view draws y downwards and has no
y-up setting, so everything is logged under the `tank` entity, whose transform flips y: the logged
positions stay physical (m, y up) and gravity points down the screen. The view's bounds are fixed
(no zoom drift between frames) to the region the fluid can reach (`reach`), not the whole tank.
Particles are coloured by speed through viridis from CMAP_START (its darkest purples vanish on the
viewer's dark theme), from 0 to the run's speed scale; a colour bar above the region and the view's
title state the key. The recording and its application id are named by the case.

Everything is on the `frame` (output index) and `sim_time` (simulated seconds) timelines. Each
case has its own `RecordingStream` with a unique recording id (several cases can share one process
under Hydra's basic launcher). Its encoded bytes are held by Rerun (a binary stream, about 4 kB per
frame of 500 particles) and written by Python when the case ends, to a temporary name renamed on
success: Rerun's own file sink stops on a write error (a full disk, a file-size limit) with no error
raised, and its `flush` then waits, at times forever, for a writer thread that has died
(tests/pipeline/test_trust.py hung 1 run in 4 under `ulimit -f`); Python's write raises OSError.
"""

import math
import os
import re
import uuid
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..core.emitters import EWIDTH, EX, EY
from ..core.state import FLUID
from ..diagnostics import SCENE_VARIABLES, VARIABLES

# The diagnostics every case plots, then the scene's own (the first of each SCENE_VARIABLES entry:
# the dimensional one), then the time step; labels for the panels (units come from VARIABLES).
COMMON = ("kinetic_energy", "potential_energy", "max_speed", "density_error_max")
LAST = ("dt",)
LABELS = {
    "kinetic_energy": "kinetic energy",
    "potential_energy": "potential energy",
    "max_speed": "max speed",
    "density_error_max": "max density error |ρ−ρ0|/ρ0",
    "front_position": "surge front position",
    "column_height": "column height at the back wall",
    "pool_height": "pool height",
    "dt": "time step",
}
# Viridis from this fraction up: its darkest purples vanish on the viewer's dark theme.
CMAP_START = 0.2
# Seconds Rerun may take to encode what is still queued when a case ends (milliseconds measured).
FLUSH_TIMEOUT = 120.0
# The root entity: the 2D view draws y downwards, this flips it so gravity points down the screen.
ROOT = "tank"
FLIP = (1.0, -1.0, 1.0)


def _viridis(u: np.ndarray) -> np.ndarray:
    """RGB (M, 3) uint8 of speed fractions u (M,) in [0, 1] (clipped) through viridis
    from CMAP_START to 1."""
    from matplotlib import colormaps

    c = CMAP_START + (1.0 - CMAP_START) * np.clip(u, 0.0, 1.0)
    return (colormaps["viridis"](c)[:, :3] * 255).astype(np.uint8)


def units_text(cf: str) -> str:
    """A CF unit string as a reader writes it: "J m-1" -> "J/m", "m s-1" -> "m/s", "1" -> ""."""
    if cf == "1":
        return ""
    num, den = [], []
    for tok in cf.split():
        base = tok.rstrip("-0123456789")
        power = tok[len(base):]
        if power.startswith("-"):
            den.append(base + ("" if power == "-1" else power[1:]))
        else:
            num.append(tok)
    return " ".join(num) + ("/" + "/".join(den) if den else "")


def plotted(case) -> tuple[str, ...]:
    """The diagnostics the recording plots for `case`: one panel each."""
    own = tuple(SCENE_VARIABLES[d][0] for d in case.diagnostics if d in SCENE_VARIABLES)
    return COMMON + own + LAST


# Models that work in SI units; the others (the report's `paper`: width 5, ρ0 = 1, g = 9.81/1000)
# in units of their own, with times in seconds like every model (core/models.py).
SI_MODELS = ("wcsph",)


def si_units(coords: dict | None) -> bool:
    """Whether the case's model (coords["model"]; the default model wcsph when absent) is SI."""
    return str((coords or {}).get("model", "wcsph")) in SI_MODELS


def panel_name(name: str, si: bool = True) -> str:
    """A time-series panel's title: its label and units, e.g. "kinetic energy (J/m)"."""
    cf = VARIABLES[name][1]
    u = units_text(cf) if si or cf in ("1", "s") else "model units"
    return f"{LABELS.get(name, name)} ({u})" if u else LABELS.get(name, name)


def case_title(case, coords: dict | None = None) -> str:
    """The case as a reader names it: scenario, viscosity with units, model and any other swept
    key, e.g. "dam · μ = 0.25 Pa·s · wcsph"."""
    unit = " Pa·s" if si_units(coords) else " (model units)"
    coords = dict(coords or {})
    scene = coords.pop("scenario", case.scene)
    mu = coords.pop("viscosity", case.info["mu"])
    model = coords.pop("model", None)
    parts = [str(scene), f"μ = {mu:.3g}{unit}"] + ([str(model)] if model else [])
    parts += [f"{k}={v}" for k, v in coords.items()]
    return " · ".join(parts)


def reach(case) -> tuple[float, float, float, float]:
    """The region the fluid can reach (x0, x1, y0, y1), model length units: the domain's width,
    from its floor to twice the initial fluid's top or 0.1 L above the highest nozzle, whichever
    is higher, within the domain.

    The dam's tank is 3 L high for the rare run-up jet; fitting the view to it makes the water a
    thin band. Twice the column's height holds the run-up on the far wall (μ = 0.25 Pa·s, 500
    particles: 99 % of the particles stay below 0.96 m at H = 0.5 m; a few spray drops go higher,
    out of view until the user zooms out).
    """
    d = case.domain
    pa = case.particles
    fluid = (pa.kind == FLUID) & pa.active
    top = float(pa.x[fluid, 1].max()) + 0.5 * case.info["dx"] if fluid.any() else d.ymin
    y1 = d.ymin + 2.0 * (top - d.ymin)
    if len(case.emitters):
        y1 = max(y1, float(case.emitters[:, EY].max()) + 0.1 * case.info.get("L", d.xmax - d.xmin))
    return d.xmin, d.xmax, d.ymin, min(d.ymax, y1)


def application_id(case, coords: dict | None = None) -> str:
    """The case as a Rerun application id, which allows only letters, digits, spaces, "_", "-"
    and ":" (Rerun rewrites any other and appends a hash): "sphsweep dam mu 0_25 wcsph"."""
    coords = dict(coords or {})
    parts = ["sphsweep", str(coords.pop("scenario", case.scene)),
             f"mu {coords.pop('viscosity', case.info['mu']):g}", str(coords.pop("model", ""))]
    parts += [f"{k} {v}" for k, v in coords.items()]
    return re.sub(r"[^A-Za-z0-9 _:-]", "_", " ".join(p for p in parts if p))


class Recording:
    """An observer that logs every `stride`-th output of a case to `path` (.rrd).

    The recording and its application id are named by the case (`case_title` of coords, the
    case's sweep coordinates: scenario, viscosity, model and the other swept keys), so recordings
    of several cases open side by side, each with its own layout (the viewer keeps one blueprint
    per application id). Speeds are coloured from 0 to speed_scale (the model's speed unit, m/s for
wcsph; clipped above); the nozzles of a scene with emitters are drawn.
    """

    def __init__(self, path: Path, case, coords: dict | None = None, stride: int = 1,
                 speed_scale: float = 1.0):
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        self.stride = max(1, int(stride))
        self.speed_scale = speed_scale
        self.radius = 0.5 * case.info["dx"]
        self.frames = 0
        self.calls = 0
        self.plotted = plotted(case)
        self.title = case_title(case, coords)
        self.si = si_units(coords)
        self.recording_id = str(uuid.uuid4())
        self.rec = rr.RecordingStream(application_id(case, coords), recording_id=self.recording_id)
        self.stream = self.rec.binary_stream()
        # What save(default_blueprint=...) sends: the layout a "reset blueprint" returns to.
        self.rec.send_blueprint(self.blueprint(case), make_active=False, make_default=True)
        self.rec.send_recording_name(self.title)
        self.rec.log(ROOT, rr.Transform3D(scale=FLIP), static=True)
        walls = [np.asarray(seg, dtype=float) for seg in case.walls]
        if walls:
            self.rec.log(f"{ROOT}/walls", rr.LineStrips2D(walls, colors=[[200, 200, 200]]), static=True)
        if len(case.emitters):
            e = case.emitters
            nozzles = [np.array([[x - w / 2, y], [x + w / 2, y]])
                       for x, y, w in zip(e[:, EX], e[:, EY], e[:, EWIDTH])]
            self.rec.log(f"{ROOT}/nozzles", rr.LineStrips2D(nozzles, colors=[[230, 120, 60]],
                                                           radii=0.25 * case.info["dx"]), static=True)
        self._log_colour_key(case)
        for name in self.plotted:
            self.rec.log(f"diagnostics/{name}", rr.SeriesLines(names=LABELS.get(name, name)),
                         static=True)

    def speed_key(self) -> str:
        """The colour key in words, e.g. "colour: speed 0–3.1 m/s, viridis"."""
        unit = " m/s" if self.si else " (model units)"
        return f"colour: speed 0–{self.speed_scale:.2g}{unit}, viridis"

    def blueprint(self, case) -> rrb.Blueprint:
        """The layout: the flow, fixed to the region the fluid can reach, beside one plot per
        diagnostic, two a row, each titled with its units."""
        x0, x1, y0, y1 = reach(case)
        pad = 0.04 * (x1 - x0)
        # y is flipped (FLIP): the view's range is of -y. Above the region: the colour bar.
        bounds = rrb.VisualBounds2D(x_range=[x0 - pad, x1 + pad],
                                    y_range=[-(y1 + 3.5 * pad), -(y0 - pad)])
        flow = rrb.Spatial2DView(origin="/", contents=[f"/{ROOT}/**"], visual_bounds=bounds,
                                 name=f"{self.title} — {self.speed_key()}")
        plots = [rrb.TimeSeriesView(origin=f"/diagnostics/{k}", name=panel_name(k, self.si),
                                    plot_legend=rrb.PlotLegend(visible=False))
                 for k in self.plotted]
        # Two plots a row (tall enough for several ticks); an odd last one takes the whole row.
        rows = [rrb.Horizontal(*plots[i:i + 2]) if i + 1 < len(plots) else plots[i]
                for i in range(0, len(plots), 2)]
        return rrb.Blueprint(
            rrb.Horizontal(flow, rrb.Vertical(*rows), column_shares=[1, 1]),
            collapse_panels=True,
        )

    def _log_colour_key(self, case) -> None:
        """A horizontal speed colour bar above the region, right half, with its ends labelled
        below it (labels are drawn centred on their points)."""
        x0, x1, y0, y1 = reach(case)
        w = x1 - x0
        n = 32
        xs = np.linspace(x0 + 0.45 * w, x1 - 0.05 * w, n + 1)
        y, r = y1 + 0.08 * w, 0.015 * w
        segs = [np.array([[xs[i], y], [xs[i + 1], y]]) for i in range(n)]
        self.rec.log(f"{ROOT}/colour_key/bar",
                     rr.LineStrips2D(segs, radii=r, colors=_viridis((np.arange(n) + 0.5) / n)),
                     static=True)
        unit = " m/s" if self.si else ""
        self.rec.log(f"{ROOT}/colour_key/labels",
                     rr.Points2D([[xs[0] - 0.1 * w, y], [xs[0], y - 3 * r], [xs[-1], y - 3 * r]],
                                 radii=0.0, colors=[[230, 230, 230]],
                                 labels=["speed", "0", f"{self.speed_scale:.2g}{unit}"],
                                 show_labels=True),
                     static=True)

    def log(self, k: int, t: float, state, diagnostics: dict) -> None:
        """Log output k (time t, s) if it falls on the stride."""
        self.calls += 1
        if k % self.stride:
            return
        f = state.fluid
        speed = np.sqrt((state.v[f] ** 2).sum(1))
        self.rec.set_time("frame", sequence=k)
        self.rec.set_time("sim_time", duration=float(t))
        self.rec.log(f"{ROOT}/particles", rr.Points2D(state.x[f], radii=self.radius,
                                                      colors=_viridis(speed / self.speed_scale)))
        for name in self.plotted:
            if name in diagnostics and np.isfinite(diagnostics[name]):
                self.rec.log(f"diagnostics/{name}", rr.Scalars(float(diagnostics[name])))
        self.frames += 1

    def close(self, keep: bool = True) -> None:
        """Encode what was logged, write it, check it, rename it into place (or drop it when keep
        is False).

        A write error (a full disk, a file-size limit) raises OSError. The written file is also
        read back, and one that lacks any logged frame is removed and an OSError raised, so a case
        never counts a damaged recording as written (tests/pipeline/test_trust.py).
        """
        try:
            data = self.stream.read(flush=True, flush_timeout_sec=FLUSH_TIMEOUT) or b""
        finally:
            self.rec.disconnect()
        if not keep:
            return
        try:
            with open(self.tmp, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
        except OSError as e:
            self.tmp.unlink(missing_ok=True)
            raise OSError(f"{self.path.name} could not be written: {e}") from e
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
        if str(chunk.entity_path) != f"/{ROOT}/particles":
            continue
        rb = chunk.to_record_batch()
        frames = rb.column("frame").to_pylist()
        positions = rb.column("Points2D:positions").to_pylist()
        out.extend((int(f), len(p)) for f, p in zip(frames, positions))
    return sorted(out)
