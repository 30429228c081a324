"""Models: named presets of the core's parts (kernel, EOS, forms, integrator, walls, time step).

`paper` is the report's Table 1 and Algorithm 1; `wcsph` is weakly compressible SPH in SI units, the
model meant to match experiment. A model is a frozen `Model`; `params` turns it, with a scene's
spacing, viscosity and domain, into the `Params` tuple the compiled loops take.

Where the report contradicts itself, `paper` makes the smallest change that runs, and says so beside
the field (docs/references.md §1 lists the defects):
- h: the report's "kernel distance h = 20" next to a neighbour radius of 1.75 × spacing makes the
  kernel flat over the neighbours (W(0.875)/W(0) ≈ 0.994); we take the support radius h to be that
  neighbour radius, 1.75 × spacing.
- mass: "1000 for all particles" with rest density 1 gives ρ ≈ 1000 ρ0 at rest; we take the mass
  that gives ρ0 exactly on the initial lattice (kernels.lattice_mass; ≈ ρ0 · spacing²).
- kernels: poly6 is printed as (h² − |r|)²; we use Müller's (h² − r²)³. The printed constants are
  3D ones; `kernel: muller2d` (default) uses the 2D constants, `kernel: report3d` the printed ones.
- pressure force: printed with "P_ix + P_jx" and an extra |r_ij|²; we use Müller's symmetric
  −Σ m_j (p_i + p_j)/(2ρ_j) ∇W_spiky.
- spacing: "width/10" would need a column 12.5 high in a tank 5 wide to hold 500 particles; the
  spacing instead follows from the particle count and the scene's fluid area (scenes/).
- time step: the report gives none; the adaptive CFL/viscous/force limits choose it.
"""

import math
from dataclasses import dataclass, field, replace

from .kernels import get_kernel
from .params import (AV_SWITCHES, BOUNDARIES, DENSITY_FORMS, EOS, INTEGRATORS, KERNEL_SHAPES, OPERATORS, PRESSURE_FORMS,
                     TIMESTEPS, VISCOSITY_FORMS, Params, code)
from .state import Domain
from .terms import artificial_viscosity


@dataclass(frozen=True)
class Model:
    """A named preset. Lengths in the model's unit (m for wcsph), times in s, densities kg/m³."""

    name: str
    # Wendland C2: its gradient and Morris Laplacian are better normalised on a lattice than
    # Müller's spiky at the same h (kernels.py); `paper` keeps Müller's.
    kernel: str = "wendland2d"
    eos: str = "tait"
    density: str = "continuity"
    pressure: str = "momentum"
    viscosity: str = "morris"
    integrator: str = "verlet"  # integrators.py: why not leapfrog
    boundary: str = "wall_particles"
    timestep: str = "adaptive"
    # Support radius / spacing: 24 lattice neighbours. 3 rather than 2.5 (20), from the accuracy
    # ladders (docs/accuracy.md, "h = 3 dx by default"): 17 of make accuracy's 18 wcsph errors
    # lower, by 1.03–4 × (the coarsest column's higher); the Wendland gradient's and Laplacian's
    # lattice sums are 0.996 and 0.984 of exact at 3 dx, 0.966 and 0.955 at 2.5 dx (make
    # accuracy's operator table); about 1.2 × the cost per particle-step for a 1.2 × longer step
    # (dt scales with h); the stability map still 108 of 108 at safety ≤ 1.
    h_over_dx: float = 3.0
    length_scale: float = 1.0  # the scenes' reference length L (tank width), model units
    rho0: float = 1000.0
    gravity: float = 9.81
    gas_k: float = 0.0  # ideal gas p = k (ρ − ρ0)
    c0_factor: float = 10.0  # Tait c0 = c0_factor × the scene's largest expected speed
    gamma: float = 7.0
    # No clamp p ≥ 0 (PySPH's TaitEOS has none either): with it, a particle whose continuity
    # density fell below ρ0 (a falling jet stretched, a film spreading on the floor) felt no force to
    # bring it back and carried the deficit into the pool; the Fig. 1 streams' bulk density error
    # (99th percentile) peaked at 26–32 % at μ = 0.25 against 2.4–2.8 % without it (make fig1), and the Martin &
    # Moyce front came 1 point nearer the data (docs/accuracy.md, "The pressure clamp"). The
    # tensile clumping it guards against did not show with Wendland's kernel (Fig. 1 snapshots,
    # the stability map, the long runs at rest).
    clamp_pressure: bool = False
    # K / c0² of the wall contact force (terms/wall_contact.py). 0.05 let a splash of the Fig. 1 multi_stream
    # (500 particles, μ = 0.25, Wendland kernel, whose gradient vanishes at r → 0) through the
    # right wall at t = 0.87 s; 0.1 holds it (measured). It acts only closer than dx to a wall
    # particle, so fluid at rest (dx from the first wall row) does not feel it.
    wall_repulsion: float = 0.1
    av_alpha: float = 0.02  # Monaghan 1992 artificial viscosity, against impact splashes
    # none | viscous: with viscous the artificial viscosity adds only what the fluid's own
    # viscosity leaves of its ν_AV = α c0 ĥ / 8 (terms/artificial_viscosity.py): water keeps 99 % of
    # α (Martin & Moyce), the Fig. 1 cases at μ = 0.25 Pa·s 87–89 %, at μ = 2.5 Pa·s, Taylor–Green,
    # Poiseuille and the manufactured flows none. With the corrected divergence (below) it takes
    # Taylor–Green's decay-rate error from 0.0455 to 0.0071 at 50 × 50 (the term had been an 8 %
    # excess viscosity there). The default, with that divergence, since 2026-12-22 (docs/accuracy.md,
    # "The corrected divergence by default"; +solver=wcsph_standard is the standard pair).
    av_switch: str = "viscous"
    delta: float = 0.1  # δ-SPH (Molteni & Colagrossi 2009; 0.1 is the usual value)
    # δ-SPH without the hydrostatic density difference (Fourtakis et al. 2019; terms/density_diffusion.py):
    # Molteni & Colagrossi's term diffuses the column's own density gradient where a kernel support is
    # cut (the floor, the surface), so a tank at rest loses pressure at its floor without end
    # (20 × 20 at h = 2.5 dx: 0.57 % off its column at 4 √(L/g), 3.5 % at 8, 7.7 % at 16; with
    # this, 2.2–2.6 %, steady; at 3 dx 0.65–0.82 %). The default from df83e2a to 2026-12-24 (the
    # stability map held 108 of 108 cells with 150 backstop catches against 1,100, Fig. 1's bulk
    # density error unchanged, 3–4 % per particle-step; docs/accuracy.md, "δ-SPH and the tank at
    # rest"); delta_gradient (below) now takes the hydrostatic difference out of the pairs that do
    # not take the gradients, and this must be false beside it (+solver=wcsph_divergence: on).
    delta_hydrostatic: bool = False
    # δ-SPH's gradient form (Antuono, Colagrossi, Marrone & Molteni 2010; terms/density_diffusion.py):
    # ψ_ij less the particles' renormalised density gradients, so that the term vanishes for a
    # linear density (a column at rest, wherever the support is cut: delta_hydrostatic then has
    # nothing to do and must be false) and is of higher order for a smooth one. The default since
    # 2026-12-24, with divergence_laplacian (below; docs/accuracy.md, "δ-SPH's gradient form by
    # default"; +solver=wcsph_divergence: the default before, with delta_hydrostatic).
    delta_gradient: bool = True
    # Particle shifting's A in D = A ĥ |v|max dt (2 is δ+-SPH's, Sun et al. 2017; terms/shifting.py).
    # On, since the ladders (docs/accuracy.md, "Particle shifting on by default") improve with it on
    # every scene but Poiseuille (+1.6 % at 40 across): hydrostatic 1.19 → 0.61 % at 20 × 20,
    # Taylor–Green's decay-rate error 2.54 → 1.24 at 50 × 50, the manufactured flows 0.21 → 0.14,
    # the stability map still 108 of 108 at safety ≤ 1, for 11–18 % more time per particle-step.
    shifting: float = 2.0
    # standard | corrected | laplacian | divergence | divergence_laplacian: which of the bulk's
    # operators are corrected
    # (terms/correction.py). divergence: the continuity equation's ∇·v alone, exact for a linear
    # velocity on any arrangement. The standard divergence of a strained arrangement is
    # tr(∇v M) ≠ 0 where M ≠ I, so a Taylor–Green vortex's density (and mean pressure) rose by 2.5 %
    # in 0.25 L/U, 5 × its dynamic pressure, and the momentum form turned that into noise: the
    # decay-rate error 0.854 → 0.0455 at 50 × 50 (AV kept), the manufactured flows 1.5–6 × lower.
    # The default since 2026-12-22, with the viscous share above: Taylor–Green within 1.9 / 0.86 /
    # 0.11 % at 25² / 50² / 100² (0.49 / 0.85 / 0.30 standard), the manufactured flows 1.6–2.5 ×
    # lower, Martin & Moyce's front 0.1–0.3 points nearer the data, the tank and Poiseuille 3 % and
    # 8 % above the standard's (0.536 % at 40 × 40, 1.17 % at 20 across), the stability map 108 of
    # 108 at safety ≤ 1 once it is also kept away from a cut support (terms/correction.py; each
    # variant before lost one inviscid cell of the 108)
    # (docs/accuracy.md, "The corrected divergence by default"; +solver=wcsph_standard: the standard).
    # divergence_laplacian (the divergence and Morris's Laplacian corrected) is the default since
    # 2026-12-24, with δ-SPH's gradient form (above): the exact Laplacian had exposed the ∇²ρ
    # term's dissipation of Taylor–Green's energy, which Morris's 1.6 % viscosity shortfall had
    # hidden (docs/accuracy.md, "δ-SPH's gradient form by default").
    operators: str = "divergence_laplacian"
    no_slip: bool = True
    wall_damp: float = 0.0
    floor_damp: float = 0.0
    v_max: float = 0.0
    velocity_damp: float = 1.0
    dt: float = 0.0  # fixed step (s); with timestep=adaptive only the first guess
    # PySPH's 0.25, 0.125, 0.25 are per smoothing length, which is half our support radius h:
    # cfl 0.125 is PySPH's. wcsph takes four times that (issue 16, docs/stability.md "The default
    # step"): `verlet` is neutral to 7.3 × it in the linear analysis (5.5 × with δ-SPH); with
    # particle shifting on, the stability map is stable on all 108 cells at safety ≤ 1 at 0.5
    # (it lost one of 54 at 0.5 as safety 2 on f3c230c's core, where the viscous limit doubled
    # too), and with the compressed fluid's sound speed in the limit (timestep.py) every
    # accuracy-ladder error at 0.5 is within 2.7 % of its value at 0.375 (8 of 18 lower) and a
    # wall bounce creates no energy. 0.625 passes the ladders too, but its bounce gains and it
    # sits at 0.97 of the smallest predicted linear edge.
    # verlet's linear edge with δ-SPH's gradient form is CFL 0.606 (1.21 × this). leapfrog and
    # symplectic_euler need Molteni & Colagrossi's δ-SPH and CFL 0.12 (their edge 0.122; with the
    # gradient form 0.040: conf/solver/wcsph_leapfrog.yaml sets both, app/config.py warns past an
    # edge; docs/stability.md, "The linear analysis with δ-SPH's gradient form").
    cfl: float = 0.5
    visc_number: float = 0.03125
    force_number: float = 0.177
    safety: float = 1.0
    guard_speed_factor: float = 1.0  # guard speed = factor × c0 (Tait) or × v_max-or-c (ideal gas)
    guard_density: float = 0.3
    # Tait only: the compression guard is at least this × the expected Mach number. A jet that hits
    # a wall at speed v compresses the fluid by about v/c0 (water hammer, ρ c0 v), twice that where
    # it reflects; at c0_factor = 5 that is 0.4, and a fixed 0.3 stopped two sound stream runs of
    # the stability map at their impact on the floor (measured). 3 = twice the water hammer and
    # half again; at c0_factor ≥ 10 the 0.3 above is the larger.
    guard_density_mach: float = 3.0
    # Kinetic energy can only come from the potential and kinetic energy present at the start or
    # brought in by emitters; twice that means energy is being created (a blow-up too slow for the
    # speed guard: the paper dam at visc_number 0.15 gained 500× at speeds far under the guard).
    guard_energy: float = 2.0
    reorder_every: int = 20
    notes: dict = field(default_factory=dict, compare=False, hash=False)

    def with_(self, **changes) -> "Model":
        """A copy with fields replaced; unknown names fail with the list of fields."""
        unknown = set(changes) - set(self.__dataclass_fields__)
        if unknown:
            raise ValueError(f"model: unknown key(s) {sorted(unknown)}; allowed: "
                             f"{sorted(f for f in self.__dataclass_fields__ if f != 'notes')}")
        return replace(self, **changes)


MODELS: dict[str, Model] = {
    "paper": Model(
        name="paper",
        kernel="muller2d",
        eos="ideal_gas",
        density="summation",
        pressure="muller",
        viscosity="muller",
        integrator="paper",
        boundary="clamp_damp",
        timestep="adaptive",
        h_over_dx=1.75,  # Table 1: neighbour radius 1.75 × spacing, taken as the support radius
        length_scale=5.0,  # Table 1: width 5
        rho0=1.0,  # Table 1
        gravity=0.00981,  # Table 1: −9.81/1000
        gas_k=5.0 / 1000.0,  # Table 1: k = width/1000
        clamp_pressure=False,
        av_alpha=0.0,
        av_switch="none",
        operators="standard",  # the report's sums as printed
        wall_repulsion=0.0,
        delta=0.0,
        delta_hydrostatic=False,  # no δ-SPH
        delta_gradient=False,
        shifting=0.0,  # the report moves particles only by their velocity
        wall_damp=0.09,  # Table 1
        floor_damp=0.05,  # Table 1
        v_max=2.0,  # Table 1
        velocity_damp=0.5,  # Table 1
        # Müller's explicit viscosity: the paper dam at μ = 2.5 (500 particles, 1 √(L/g)) ran
        # stable at visc_number 0.1 and blew up at 0.15 (measured); half the edge, twice the
        # default's step.
        visc_number=0.0625,
        cfl=0.125,  # PySPH's; the report's integrator is not `verlet` (its map: docs/stability.md)
        guard_speed_factor=10.0,  # 10 × V_max
        guard_density=50.0,  # the ideal gas here compresses several-fold under its own weight
        notes={
            "h": "support radius = neighbour radius 1.75 × spacing (Table 1's h = 20 dropped)",
            "mass": "lattice mass giving rho0 on the initial lattice (Table 1's 1000 dropped)",
            "kernel": "Müller's poly6 (h²−r²)³ with 2D constants; report3d gives the printed 3D ones",
            "pressure": "Müller's symmetric (p_i+p_j)/(2 rho_j) form",
            "spacing": "from the particle count and the scene's fluid area, not width/10",
            "dt": "adaptive CFL/viscous/force limits (the report gives no time step)",
        },
    ),
    "wcsph": Model(name="wcsph"),
}


def get_model(name: str) -> Model:
    """The model registered as `name`."""
    try:
        return MODELS[name]
    except KeyError:
        raise ValueError(f"model: unknown value {name!r}; allowed: {sorted(MODELS)}") from None


def sound_speed_for(model: Model, expected_speed: float) -> float:
    """c0 (m/s): Tait's from the expected speed; the ideal gas's √k."""
    if model.eos == "tait":
        return model.c0_factor * expected_speed
    return math.sqrt(model.gas_k)


def params(model: Model, *, dx: float, mu: float, domain: Domain, expected_speed: float,
           c0: float | None = None, gravity: tuple[float, float] | None = None,
           dt: float | None = None, ramp_time: float = 0.0,
           forcing: tuple[int, float, float, float] = (0, 0.0, 0.0, 0.0)) -> Params:
    """The `Params` of `model` for spacing dx (m), dynamic viscosity mu (Pa·s) and a domain.

    expected_speed (m/s) sets Tait's c0 (unless c0 is given) and the guards; gravity (m/s²) is any
    body force, (0, −g) by default; ramp_time (s) eases it in from 0 (the hydrostatic scene);
    forcing: a manufactured solution's (code, U m/s, P Pa, L m) (terms/forcing.py; scenes/mms.py).
    """
    if not dx > 0:
        raise ValueError(f"spacing: must be > 0, got {dx}")
    if not mu >= 0:
        raise ValueError(f"viscosity: must be ≥ 0, got {mu}")
    if model.delta_gradient and model.delta_hydrostatic:
        raise ValueError("delta_gradient: true needs delta_hydrostatic: false (the renormalised "
                         "density gradients already leave a column's hydrostatic density alone); "
                         "got delta_hydrostatic=true")
    if model.integrator == "verlet" and model.density != "continuity":
        raise ValueError(f"integrator: 'verlet' integrates the continuity density; got density="
                         f"{model.density!r} (use integrator 'leapfrog' with summation density)")
    kernel = get_kernel(model.kernel)
    h = model.h_over_dx * dx
    cw, cg, cl = kernel.coefficients(h)
    c = c0 if c0 is not None else sound_speed_for(model, expected_speed)
    gx, gy = gravity if gravity is not None else (0.0, -model.gravity)
    if model.eos == "tait":
        guard_speed = model.guard_speed_factor * c
        guard_density = max(model.guard_density, model.guard_density_mach * expected_speed / c)
    else:
        guard_speed = model.guard_speed_factor * max(model.v_max, c, expected_speed)
        guard_density = model.guard_density
    first_dt = dt if dt is not None else (model.dt if model.dt > 0 else 0.1 * h / (c + expected_speed))
    return Params(
        h=h, dx=dx, cw=cw, cg=cg, cl=cl, kernel_shape=KERNEL_SHAPES[kernel.shape], rho0=model.rho0, gx=gx, gy=gy,
        ramp_time=float(ramp_time),
        eos=code(EOS, "eos", model.eos), k_gas=model.gas_k, c0=c, gamma=model.gamma,
        clamp_pressure=model.clamp_pressure,
        pressure_form=code(PRESSURE_FORMS, "pressure", model.pressure),
        viscosity_form=code(VISCOSITY_FORMS, "viscosity_form", model.viscosity) if mu > 0 else 0,
        mu=float(mu),
        density_form=code(DENSITY_FORMS, "density", model.density),
        av_alpha=artificial_viscosity.alpha_applied(
            model.av_alpha, code(AV_SWITCHES, "av_switch", model.av_switch), mu / model.rho0, c, 0.5 * h),
        wall_repulsion=model.wall_repulsion,
        delta=model.delta,
        delta_hydrostatic=1.0 if model.delta_hydrostatic else 0.0,
        delta_gradient=1.0 if model.delta_gradient else 0.0,
        shifting=model.shifting,
        operators=code(OPERATORS, "operators", model.operators),
        forcing=int(forcing[0]), forcing_u=float(forcing[1]), forcing_p=float(forcing[2]),
        forcing_l=float(forcing[3]),
        integrator=code(INTEGRATORS, "integrator", model.integrator),
        boundary=code(BOUNDARIES, "boundary", model.boundary),
        no_slip=model.no_slip,
        wall_damp=model.wall_damp, floor_damp=model.floor_damp, v_max=model.v_max,
        velocity_damp=model.velocity_damp,
        xmin=domain.xmin, xmax=domain.xmax, ymin=domain.ymin, ymax=domain.ymax,
        periodic_x=domain.periodic_x, periodic_y=domain.periodic_y,
        timestep=code(TIMESTEPS, "timestep", model.timestep),
        dt=float(first_dt), cfl=model.cfl, visc_number=model.visc_number,
        force_number=model.force_number, safety=model.safety,
        dt_min=1e-9 * math.sqrt(h / max(abs(gy), abs(gx), 1e-30)) if (gx or gy) else 1e-12,
        guard_speed=guard_speed, guard_density=guard_density,
        guard_energy=model.guard_energy,
        guard_margin=0.5 * dx, reorder_every=model.reorder_every,
    )
