"""The kick-drift presets (`+solver=wcsph_leapfrog`, `wcsph_symplectic`) on a Fig. 1 stream (slow).

Before dabd302 both diverged on the single stream at μ = 0.25 Pa·s even with the pressure clamp
(compression, t = 1.516 and 1.55 s, 0.1 s after the nozzle stops: δ-SPH's hydrostatic difference
grew as (ρ/ρ0)^(2−γ) in the thinned tail, terms/density_diffusion.hydrostatic_factor), and
without the clamp by t = 0.26 s (tension). With the presets as composed (the clamp on since
2026-12-25) every Fig. 1 case completes (docs/stability.md, "The kick-drift presets on Fig. 1").
The case is composed from conf/ as a user's command line would, so the test holds the presets'
files, not a copy of their values. About 5 s each once compiled (the two integrators' variants
compile once, ~1 min each).
"""

from pathlib import Path

import numba
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from sphsweep.app.config import validate
from sphsweep.core.solver import Solver
from sphsweep.scenes import get_scene

pytestmark = pytest.mark.slow

CONF = Path(__file__).resolve().parents[2] / "conf"


@pytest.mark.parametrize("preset", ["wcsph_leapfrog", "wcsph_symplectic"])
def test_kick_drift_preset_pours_the_single_stream_to_the_end(preset):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        run = validate(compose("config", overrides=["+scenario=single_stream", "viscosity=0.25",
                                                    f"+solver={preset}"]))
    assert run.model.clamp_pressure and not run.model.delta_gradient and run.model.delta_hydrostatic
    numba.set_num_threads(1)
    case = get_scene(run.scene).build(run.model, run.viscosity, **run.scene_params)
    solver = Solver(case.particles, case.domain, case.params, case.emitters)
    solver.advance_to(case.end_time)
    st = solver.state
    fluid = (st.kind == 0) & st.active
    assert solver.status == "running", solver.status
    assert solver.t == pytest.approx(case.end_time)
    # The whole pour is in the tank (500 particles) and nothing has run away: the largest
    # compression at the end is a splash's (the sampled maximum over the run reached 5.5–6.7 % on
    # this case with either preset, measured; the diverged runs of before left 1e8).
    assert fluid.sum() == case.info["n_fluid"]
    assert np.isfinite(st.v[fluid]).all()
    assert ((st.rho[fluid] - run.model.rho0) / run.model.rho0).max() < 0.1
