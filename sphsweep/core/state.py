"""Particle state and the simulation box: a struct of arrays and its domain, nothing else."""

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

FLUID = np.int8(0)
WALL = np.int8(1)


@dataclass(frozen=True)
class Domain:
    """The box the fluid lives in, in metres (or the model's length unit).

    Fluid particles must stay inside [xmin, xmax] × [ymin, ymax]; a fluid particle found outside it
    is a leak and stops the run (see solver.py). An axis marked periodic wraps instead of holding
    walls; its length must be at least 3 h so the cell stencil sees each neighbour once.
    """

    xmin: float
    xmax: float
    ymin: float
    ymax: float
    periodic_x: bool = False
    periodic_y: bool = False

    def __post_init__(self):
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise ValueError(
                f"domain: need xmax > xmin and ymax > ymin, got x [{self.xmin}, {self.xmax}], "
                f"y [{self.ymin}, {self.ymax}]"
            )

    @property
    def lx(self) -> float:
        """Width xmax − xmin (m)."""
        return self.xmax - self.xmin

    @property
    def ly(self) -> float:
        """Height ymax − ymin (m)."""
        return self.ymax - self.ymin


class ParticleArrays(NamedTuple):
    """The arrays of `Particles` as one tuple, the form the compiled loops take."""

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    rho: np.ndarray
    drho: np.ndarray
    p: np.ndarray
    mass: np.ndarray
    kind: np.ndarray
    active: np.ndarray
    pid: np.ndarray
    nnb: np.ndarray
    x_prev: np.ndarray
    grad_c: np.ndarray
    grad_v: np.ndarray
    shepard: np.ndarray
    grad_rho: np.ndarray


@dataclass
class Particles:
    """All particles of a run, fluid and wall, as a struct of arrays (N particles, 2D, per unit depth).

    x       (N, 2) float64  position (m)
    v       (N, 2) float64  velocity (m/s); for wall particles the extrapolated ghost velocity that the
                            viscous term sees (Adami et al. 2012): walls themselves never move
    a       (N, 2) float64  acceleration of the last force evaluation, gravity included (m/s²)
    rho     (N,)   float64  density (kg/m³)
    drho    (N,)   float64  rate of change of density (kg/m³/s), used by the continuity form
    p       (N,)   float64  pressure (Pa)
    mass    (N,)   float64  mass per unit depth (kg/m)
    kind    (N,)   int8     FLUID (0) or WALL (1)
    active  (N,)   bool     inactive particles (not yet emitted) are outside every loop
    pid     (N,)   int64    stable identity: arrays are reordered by cell for locality, pid is not
    nnb     (N,)   int32    neighbours within h at the last force evaluation (self and particles
                            at the very same position excluded)
    x_prev  (N, 2) float64  scratch for the report's position scheme (m)
    grad_c  (N, 2) float64  ∇C = Σ_j V_j ∇W_ij at the last force evaluation (1/m), the direction of
                            particle shifting (terms/shifting.py); 0 where shifting is off or at a
                            free surface
    grad_v  (N, 4) float64  ∇v at the last force evaluation, (∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y) (1/s), with
                            which shifting moves a particle's velocity along with it (v += δr·∇v);
                            0 where shifting is off or at a free surface
    shepard (N,)   float64  the kernel sum Σ_j V_j W_ij, self included, at the last force evaluation
                            (dimensionless; 1 in a full support, less where it is cut by a free
                            surface); 1 where no pass computes it (passes.pair_pass: which do)
    grad_rho (N, 2) float64 the renormalised density gradient L_i Σ_j V_j (ρ_j − ρ_i) ∇W_ij over fluid
                            neighbours at the last rate evaluation (kg/m⁴), for δ-SPH's gradient
                            form (model.delta_gradient, terms/density_diffusion.py); 0 where no
                            pass computes it or where L_i is not defined (spray)
    """

    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    mass: np.ndarray
    kind: np.ndarray
    active: np.ndarray
    a: np.ndarray = field(default=None)
    drho: np.ndarray = field(default=None)
    p: np.ndarray = field(default=None)
    pid: np.ndarray = field(default=None)
    nnb: np.ndarray = field(default=None)
    x_prev: np.ndarray = field(default=None)
    grad_c: np.ndarray = field(default=None)
    grad_v: np.ndarray = field(default=None)
    shepard: np.ndarray = field(default=None)
    grad_rho: np.ndarray = field(default=None)

    def __post_init__(self):
        self.x = np.ascontiguousarray(self.x, dtype=np.float64).reshape(-1, 2)
        n = self.x.shape[0]
        self.v = np.ascontiguousarray(self.v, dtype=np.float64).reshape(n, 2)
        self.rho = np.ascontiguousarray(self.rho, dtype=np.float64).reshape(n)
        self.mass = np.ascontiguousarray(self.mass, dtype=np.float64).reshape(n)
        self.kind = np.ascontiguousarray(self.kind, dtype=np.int8).reshape(n)
        self.active = np.ascontiguousarray(self.active, dtype=np.bool_).reshape(n)
        self.a = np.zeros((n, 2)) if self.a is None else np.ascontiguousarray(self.a, np.float64)
        self.drho = np.zeros(n) if self.drho is None else np.ascontiguousarray(self.drho, np.float64)
        self.p = np.zeros(n) if self.p is None else np.ascontiguousarray(self.p, np.float64)
        self.pid = np.arange(n, dtype=np.int64) if self.pid is None else np.asarray(self.pid, np.int64)
        self.nnb = np.zeros(n, np.int32) if self.nnb is None else np.asarray(self.nnb, np.int32)
        self.x_prev = self.x.copy() if self.x_prev is None else np.ascontiguousarray(self.x_prev)
        self.grad_c = (np.zeros((n, 2)) if self.grad_c is None
                       else np.ascontiguousarray(self.grad_c, np.float64).reshape(n, 2))
        self.grad_v = (np.zeros((n, 4)) if self.grad_v is None
                       else np.ascontiguousarray(self.grad_v, np.float64).reshape(n, 4))
        self.shepard = (np.ones(n) if self.shepard is None
                        else np.ascontiguousarray(self.shepard, np.float64).reshape(n))
        self.grad_rho = (np.zeros((n, 2)) if self.grad_rho is None
                         else np.ascontiguousarray(self.grad_rho, np.float64).reshape(n, 2))

    @property
    def n(self) -> int:
        """Number of particles, fluid and wall, active or not."""
        return self.x.shape[0]

    @property
    def fluid(self) -> np.ndarray:
        """(N,) bool: active fluid particles."""
        return (self.kind == FLUID) & self.active

    @property
    def wall(self) -> np.ndarray:
        """(N,) bool: wall particles."""
        return self.kind == WALL

    def arrays(self) -> ParticleArrays:
        """The arrays as a `ParticleArrays` tuple (views, not copies)."""
        return ParticleArrays(self.x, self.v, self.a, self.rho, self.drho, self.p, self.mass,
                              self.kind, self.active, self.pid, self.nnb, self.x_prev, self.grad_c,
                              self.grad_v, self.shepard, self.grad_rho)

    def copy(self) -> "Particles":
        """A deep copy."""
        return Particles(**{k: getattr(self, k).copy() for k in ParticleArrays._fields})

    def by_pid(self) -> "Particles":
        """A copy in the original (pid) order, for comparisons across reorderings."""
        order = np.argsort(self.pid, kind="stable")
        return Particles(**{k: getattr(self, k)[order].copy() for k in ParticleArrays._fields})

    @staticmethod
    def concatenate(*blocks: "Particles") -> "Particles":
        """Join blocks (fluid, walls, emitter pools) into one set; pids are renumbered 0..N-1."""
        fields = {k: np.concatenate([getattr(b, k) for b in blocks]) for k in ParticleArrays._fields}
        fields["pid"] = np.arange(fields["x"].shape[0], dtype=np.int64)
        return Particles(**fields)
