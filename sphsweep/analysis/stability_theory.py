"""Linear (von Neumann) stability of the discrete SPH scheme on a lattice at rest, and the per-case
predicted time-step limits a stability map is held against.

- the adaptive step's limits at rest, from core/timestep.py itself (`limits_py`: the one place the
  CFL, viscous and force limits are written): dt_cfl0 = cfl·h/c, dt_visc = visc_number·h²/ν,
  dt_force0 = force_number·√(h/g), and dt_adaptive0 = their minimum, the step taken at safety = 1
  (dt_adaptive_flow: the same with the scene's expected speed added to c in the CFL limit);
- dt_linear: the largest fixed step for which no Fourier mode of the model's discrete operators,
  linearised on the initial square lattice at rest, grows under the model's integrator
  (`linear_step_limit`);
- the predicted edge on the safety axis: safety_edge_rest = dt_linear / dt_adaptive0 and
  safety_edge_flow = dt_linear / dt_adaptive_flow (the adaptive step shrinks as the fluid speeds up,
  so a flowing case should hold to between the two);
- viscosity_crossover: the μ above which the viscous limit, not the CFL one, sets the step.

None of them depends on the time-step factor. With the adaptive step the published limits are
reached at safety = 1 by construction; the linear analysis says how much margin they leave.

Notes: the linear analysis ignores walls, the free surface, gravity, the pressure clamp and the
flow; artificial viscosity, which acts only on approaching pairs, is counted at half its strength.
δ-SPH's gradient form is modelled as the core runs it on a full support (the renormalised density
gradients of the rate evaluation before, so one more state per mode), less its per-pair limit (a
clip, not linear); the corrected divergence (model.operators) is modelled, the corrected Laplacian
and particle shifting are not. It is a prediction to compare with, not a guarantee.
"""

import math
from functools import lru_cache

import numpy as np

from ..core.eos import sound_speed
from ..core.kernels import get_kernel
from ..core.timestep import limits_py

# model.operators whose continuity equation takes the corrected divergence (terms/correction.py).
CORRECTED_DIVERGENCE = ("corrected", "divergence", "divergence_laplacian")


@lru_cache(maxsize=64)
def _lattice(kernel: str, h: float, dx: float, nk: int):
    """Neighbour offsets y (M, 2) of a square lattice within the support h and the kernel's
    gradients there: ∇W of the force kernel and of the density kernel (m⁻³ in 2D)."""
    ker = get_kernel(kernel)
    n = int(math.ceil(h / dx)) + 1
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    y = dx * np.stack([i.ravel(), j.ravel()], 1).astype(float)
    r = np.hypot(y[:, 0], y[:, 1])
    keep = (r > 0) & (r < h)
    y, r = y[keep], r[keep]
    grad = ker.grad_w(y, h)
    e = 1e-6 * h
    dw = (ker.w(r + e, h) - ker.w(r - e, h)) / (2 * e)  # the density kernel's W'(r)
    grad_rho = (dw / r)[:, None] * y
    # Wave vectors over the quarter of the Brillouin zone (the lattice's symmetry gives the rest).
    ks = np.linspace(0.0, math.pi / dx, nk + 1)
    k = np.stack(np.meshgrid(ks, ks, indexing="ij"), -1).reshape(-1, 2)[1:]
    return y, r, grad, grad_rho, k, ker


def lattice_operators(kernel: str, h: float, dx: float, volume: float, nk: int = 16) -> dict:
    """The linearised operators of SPH for plane waves exp(i k·x) on a square lattice at rest.

    With x_ij = x_i − x_j over the neighbours j of a lattice point and V = m/ρ0 (m²):
        G(k)   = Σ V sin(k·x_ij) ∇W_ij              (m⁻¹)  gradient/divergence: ω = c|G|
        Gρ(k)  = the same with the density kernel's gradient (summation density)
        S(k)   = Σ V |x_ij·∇W_ij| /(r² + 0.01ĥ²) (1 − cos k·x_ij), ĥ = h/2   (m⁻²)  Morris viscosity:
                 λ_v = 2νS
        D(k)   = S with /r² for Wendland's kernel (δ-SPH's exact form, terms/density_diffusion.py): λ_ρ = 2δhcD
        L(k)   = Σ V ∇²W_visc(r) (1 − cos k·x_ij)   (m⁻²)  Müller viscosity: λ_v = νL
        A(k)   = Σ V |x_ij·∇W_ij| (ê·x_ij)²/r² /(r² + 0.01ĥ²) (1 − cos k·x_ij),
                 ê = G/|G|: Monaghan's artificial viscosity on the longitudinal mode, λ = α c ĥ A
        P      = −Σ V ∇W_ij ⊗ x_ij   (2, 2; 1)  the moment a corrected operator inverts (I exactly
                 for a consistent sum)
        G_div  = P⁻¹G   (m⁻¹)  the corrected divergence's symbol
        Dg(k)  = −(P⁻¹G)·Q, Q = Σ V |x_ij·∇W_ij|/r² x_ij sin k·x_ij   (m⁻²)  δ-SPH's gradient form:
                 ψ_ij = 2(ρ_j − ρ_i) − (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·x_ji with ⟨∇ρ⟩ = −i P⁻¹G ρ̂ for a plane wave,
                 so dρ/dt = δhc(−2D ρ + Dg ρ_lag), ρ_lag the density the gradients were taken from;
                 Dg → 2D as k → 0 (the form is exact for a linear density)
    Each is an array over the wave vectors `k` (K, 2) of (0, π/dx]².
    """
    y, r, grad, grad_rho, k, ker = _lattice(kernel, float(h), float(dx), nk)
    ph = k @ y.T
    s, one_c = np.sin(ph), 1.0 - np.cos(ph)
    g = volume * (s @ grad)
    g_rho = volume * (s @ grad_rho)
    xdw = np.abs((grad * y).sum(1))
    hs = 0.5 * h  # the smoothing length, in which core/terms writes Morris's and Monaghan's 0.01 h²
    S = volume * (one_c @ (xdw / (r * r + 0.01 * hs * hs)))
    # δ-SPH's own sum: Molteni & Colagrossi's exact x·∇W/r² with Wendland (terms/density_diffusion.py).
    D = volume * (one_c @ (xdw / (r * r))) if ker.shape == "wendland" else S
    L = volume * (one_c @ ker.lap_w(r, h))
    gn = np.linalg.norm(g, axis=1)
    e = np.where(gn[:, None] > 0, g / np.where(gn > 0, gn, 1.0)[:, None], 0.0)
    proj = (e @ y.T) ** 2 / (r * r)
    A = volume * ((one_c * proj) @ (xdw / (r * r + 0.01 * hs * hs)))
    P = -volume * (grad.T @ y)
    q = xdw / (r * r) if ker.shape == "wendland" else xdw / (r * r + 0.01 * hs * hs)
    Q = volume * (s @ (q[:, None] * y))
    g_div = np.linalg.solve(P, g.T).T
    Dg = -(g_div * Q).sum(1)
    return dict(k=k, G=g, G_rho=g_rho, S=S, D=D, L=L, A=A, P=P, G_div=g_div, Dg=Dg)


def _amplification(integrator: str, density: str, dt: float, om2, lam_v, lam_rho, lam_lag=None):
    """Amplification matrices (K, n, n) of one step for each mode.

    om2: ω² (s⁻²), lam_v: velocity damping rate (s⁻¹), lam_rho: density damping rate (s⁻¹),
    lam_lag: the rate (s⁻¹) at which the density of the rate evaluation before enters dr/dt
    (δ-SPH's gradient form, whose gradients are a step behind; None: no such term).
    continuity, leapfrog (ρ integrated beside v): state (v, r = ρc/ρ0, stored a, stored dr/dt);
    verlet: (v, r, stored a); both with
    dv/dt = iω r − λ_v v and dr/dt = iω v − λ_ρ r (+ λ_lag r_lag, r_lag one more state: the r the
    last rate evaluation saw); summation: state (ξ, v, stored a), a = −ω²ξ − λ_v v.
    """
    om = np.sqrt(om2).astype(complex)
    n_k = om.shape[0]
    lag = lam_lag is not None
    if lag and density != "continuity":
        return None
    if integrator == "leapfrog" and density == "continuity":
        n = 5 if lag else 4

        def step(u):
            v, r, a, d = u[:4]
            vh, rh = v + 0.5 * dt * a, r + 0.5 * dt * d
            a2, d2 = 1j * om * rh - lam_v * vh, 1j * om * vh - lam_rho * rh
            if lag:
                d2 = d2 + lam_lag * u[4]
            return [vh + 0.5 * dt * a2, rh + 0.5 * dt * d2, a2, d2] + ([rh] if lag else [])
    elif integrator == "verlet" and density == "continuity":
        # ρ updated from the half-step v before the force (its δ-SPH term at the old ρ).
        n = 4 if lag else 3

        def step(u):
            v, r, a = u[:3]
            vh = v + 0.5 * dt * a
            dr = 1j * om * vh - lam_rho * r
            if lag:
                dr = dr + lam_lag * u[3]
            r2 = r + dt * dr
            a2 = 1j * om * r2 - lam_v * vh
            return [vh + 0.5 * dt * a2, r2, a2] + ([r] if lag else [])
    elif integrator == "leapfrog" and density == "summation":
        n = 3

        def step(u):
            x, v, a = u
            vh = v + 0.5 * dt * a
            x2 = x + dt * vh
            a2 = -om2 * x2 - lam_v * vh
            return [x2, vh + 0.5 * dt * a2, a2]
    elif integrator == "symplectic_euler" and density == "continuity":
        n = 3 if lag else 2

        def step(u):
            v, r = u[:2]
            dr = 1j * om * v - lam_rho * r
            if lag:
                dr = dr + lam_lag * u[2]
            return [v + dt * (1j * om * r - lam_v * v), r + dt * dr] + ([r] if lag else [])
    elif integrator == "symplectic_euler" and density == "summation":
        n = 2

        def step(u):
            x, v = u
            v2 = v + dt * (-om2 * x - lam_v * v)
            return [x + dt * v2, v2]
    elif integrator == "paper" and density == "summation":
        # The report's Algorithm 1: X̃ = X + dt V; a(X̃, V); X' = X̃ + dt² a; V' = (X' − X)/dt.
        n = 2

        def step(u):
            x, v = u
            xt = x + dt * v
            x2 = xt + dt * dt * (-om2 * xt - lam_v * v)
            return [x2, (x2 - x) / dt]
    else:
        return None
    m = np.zeros((n_k, n, n), complex)
    for col in range(n):
        u = [np.full(n_k, 1.0 + 0j if q == col else 0j) for q in range(n)]
        for row, val in enumerate(step(u)):
            m[:, row, col] = val
    return m


@lru_cache(maxsize=4096)
def linear_step_limit(*, kernel: str, h: float, dx: float, volume: float, c: float, nu: float,
                      integrator: str, density: str, pressure: str, viscosity: str, delta: float,
                      av_alpha: float, delta_gradient: bool = False, corrected_divergence: bool = False,
                      nk: int = 16, tol: float = 1e-3) -> float:
    """The largest fixed step dt (s) for which every mode's amplification stays ≤ 1 + tol.

    tol = 1e-3: a mode that grows by less than a factor e in 1000 steps counts as stable (runs
    here take 10³–10⁵ steps; for wcsph with `leapfrog` the edge moves from 0.86 to 1.01 of the CFL
    step between tol = 10⁻⁶ and 10⁻³, with `verlet` and for the paper model by under 0.1 %). nk = 16 wave vectors a side: the
    edge is within 0.3 % of that on 48 (measured). Cached: a sweep's cases differing only in
    the time-step factor share one analysis.

    c (m/s): the EOS's sound speed at rest (Tait c0; the ideal gas's √k); nu (m²/s): μ/ρ0, 0 for
    no viscous term. delta_gradient: δ-SPH's gradient form (model.delta_gradient) instead of
    Molteni & Colagrossi's term; corrected_divergence: the continuity equation's divergence
    corrected (model.operators divergence, divergence_laplacian or corrected). 0.0 means no step is stable (the scheme grows at any dt), inf that none
    failed up to 100 h/c; NaN for an integrator/density pairing this analysis does not model.

    Notes: leapfrog with continuity density kicks ρ beside v, which makes it forward Euler for the
    acoustic pair (v, ρ): undamped it grows at every dt, and δ-SPH, viscosity and artificial
    viscosity are what hold it; verlet (ρ from the half-step v before the force) is neutral up to
    ω dt = 2 (tests/unit/test_stability_theory.py).
    """
    ops = lattice_operators(kernel, h, dx, volume, nk)
    factor = 0.5 if pressure == "muller" else 1.0
    g = ops["G"]
    if density == "continuity":
        # The divergence's symbol P⁻¹G (corrected) or G beside the pressure gradient's G.
        div = ops["G_div"] if corrected_divergence else g
        om2 = factor * c * c * np.maximum((g * div).sum(1), 0.0)
    else:
        om2 = factor * c * c * np.maximum((g * ops["G_rho"]).sum(1), 0.0)
    lam_v = np.zeros_like(om2)
    if nu > 0 and viscosity == "morris":
        lam_v = lam_v + 2.0 * nu * ops["S"]
    elif nu > 0 and viscosity == "muller":
        lam_v = lam_v + nu * ops["L"]
    lam_v = lam_v + 0.5 * av_alpha * c * 0.5 * h * ops["A"]
    lam_rho = 2.0 * delta * h * c * ops["D"] if density == "continuity" else np.zeros_like(om2)
    lam_lag = delta * h * c * ops["Dg"] if delta_gradient and delta > 0 else None

    def stable(dt):
        m = _amplification(integrator, density, dt, om2, lam_v, lam_rho, lam_lag)
        return np.abs(np.linalg.eigvals(m)).max() <= 1.0 + tol

    if _amplification(integrator, density, 1.0, om2, lam_v, lam_rho, lam_lag) is None:
        return math.nan
    scale = min(h / c if c > 0 else math.inf, h * h / nu if nu > 0 else math.inf)
    lo, hi = 1e-6 * scale, 100.0 * scale
    if stable(hi):
        return math.inf
    if not stable(lo):
        return 0.0
    for _ in range(36):  # the bracket spans 10⁸: 36 halvings of its log leave 5e-10 relative
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def model_step_limit(model, *, h: float, dx: float, volume: float, c: float, nu: float) -> float:
    """`linear_step_limit` of the core `Model`'s scheme: its kernel, integrator, density, pressure
    and viscosity forms, δ-SPH (its gradient form, with continuity density) and artificial viscosity,
    and whether its continuity equation takes the corrected divergence (model.operators)."""
    continuity = model.density == "continuity"
    return linear_step_limit(
        kernel=model.kernel, h=h, dx=dx, volume=volume, c=c, nu=nu, integrator=model.integrator,
        density=model.density, pressure=model.pressure, viscosity=model.viscosity, delta=model.delta,
        av_alpha=model.av_alpha, delta_gradient=bool(model.delta_gradient) and continuity,
        corrected_divergence=continuity and model.operators in CORRECTED_DIVERGENCE)


def predict(model, prm, info: dict) -> dict:
    """The predicted limits of one case: its core `Model`, `Params` and the scene's info dict
    (`mass` per particle, `expected_speed`, `time_scale`).

    Times in s (the model's unit), viscosities in the model's units (μ). The keys are PREDICTED's,
    with limit_at_rest ("cfl", "viscous" or "force") besides.

    Notes: the three limits are core/timestep.py's own, so a change there moves the prediction
    with the solver (tests/unit/test_stability_theory.py::test_predicted_limits_are_the_time_steps_own).
    """
    c = float(sound_speed(prm))
    nu = prm.mu / prm.rho0 if prm.viscosity_form != 0 else 0.0
    g = math.hypot(prm.gx, prm.gy)
    v_exp = float(info.get("expected_speed", 0.0))
    # At rest gravity is the only acceleration, and no flow speed adds to c in the CFL limit.
    rest = limits_py(0.0, g, prm)
    flow = limits_py(v_exp, g, prm)
    limits = {"cfl": rest["dt_cfl"], "viscous": rest["dt_visc"], "force": rest["dt_force"]}
    dt0 = min(limits.values())
    dt_flow = min(flow.values())
    dt_lin = model_step_limit(model, h=prm.h, dx=prm.dx, volume=float(info["mass"]) / prm.rho0, c=c,
                              nu=nu)
    adaptive = model.timestep == "adaptive"
    step0 = model.safety * dt0 if adaptive else prm.dt
    return dict(
        sound_speed=c, smoothing_h=prm.h, spacing=prm.dx, expected_speed=v_exp,
        time_scale=float(info["time_scale"]),
        dt_cfl0=limits["cfl"], dt_visc=limits["viscous"], dt_force0=limits["force"],
        dt_adaptive0=dt0, dt_adaptive_flow=dt_flow, dt_linear=dt_lin,
        safety_edge_rest=dt_lin / dt0, safety_edge_flow=dt_lin / dt_flow,
        step_over_linear=step0 / dt_lin if dt_lin > 0 else math.inf,
        viscosity_crossover=prm.rho0 * prm.visc_number * prm.h * c / prm.cfl,
        limit_at_rest=min(limits, key=limits.get),
    )


PREDICTED = {  # name: (long_name, units)
    "sound_speed": ("sound speed of the EOS at rest", "model velocity unit (m s-1 for wcsph)"),
    "smoothing_h": ("kernel support radius h", "model length unit"),
    "spacing": ("particle spacing dx", "model length unit"),
    "expected_speed": ("the scene's expected largest speed", "model velocity unit"),
    "time_scale": ("time unit of the scenes, sqrt(L/g)", "s"),
    "dt_cfl0": ("CFL limit at rest, cfl h / c", "s"),
    "dt_visc": ("viscous limit, visc_number h^2 / nu (inf: no viscosity)", "s"),
    "dt_force0": ("force limit under gravity alone, force_number sqrt(h / g)", "s"),
    "dt_adaptive0": ("adaptive step at rest at safety 1: the least of the three limits", "s"),
    "dt_adaptive_flow": ("adaptive step at safety 1 with the expected speed in the CFL limit", "s"),
    "dt_linear": ("largest stable fixed step of the linearised scheme on the lattice (von Neumann)", "s"),
    "safety_edge_rest": ("predicted edge on the safety axis, dt_linear / dt_adaptive0", "1"),
    "safety_edge_flow": ("predicted edge on the safety axis with the flow, dt_linear / dt_adaptive_flow", "1"),
    "step_over_linear": ("the case's step at rest over dt_linear (> 1: predicted unstable)", "1"),
    "viscosity_crossover": ("viscosity above which the viscous limit sets the step", "model viscosity unit"),
}
