"""Bad input is refused before any compute, in one line naming the key, the value and what is allowed."""

import pytest

from tests.pipeline.test_sweep import sphsweep

CASES = [
    (["viscosity=-1"], "viscosity=-1.0 is not allowed; allowed: a dynamic viscosity from 0"),
    (["viscosity=abc"], "viscosity"),
    (["model=nope"], "model"),
    (["+foo=1"], "foo"),
    (["+scenario.n_particlez=5"], "n_particlez"),
    (["scenario.n_particles=0"], "scenario.n_particles=0 is not allowed"),
    (["scenario.n_particles=100000000"], "scenario.n_particles=100000000 is not allowed"),
    (["scenario.duration=0"], "scenario.duration=0.0 is not allowed; allowed: a finite number > 0"),
    (["scenario.output_every=10"], "scenario.output_every=10.0 is not allowed; allowed: at most scenario.duration"),
    (["scenario.spacing=-0.01"], "scenario.spacing=-0.01 is not allowed"),
    (["model.h_over_dx=9"], "model.h_over_dx=9.0 is not allowed; allowed: 1 to 5 spacings"),
    (["model.kernel=cubic"], "model.kernel='cubic' is not allowed; allowed: one of ['muller2d', 'report3d', 'wendland2d']"),
    (["model.timestep=fixed"], "model.dt=0.0 is not allowed; allowed: a step > 0 (s) when model.timestep=fixed"),
    (["threads=0"], "threads=0 is not allowed"),
    (["model.safety=0"], "model.safety=0.0 is not allowed; allowed: a finite number > 0"),
    (["model.c0_factor=-1"], "model.c0_factor=-1.0 is not allowed"),
    (["viscosity=nan"], "viscosity=nan is not allowed"),
    (["scenario.column_width=2"], "scenario.column_width=2.0 is not allowed; allowed: at most scenario.tank_width"),
    (["record_every=0"], "record_every=0 is not allowed"),
    (["snapshots=0"], "snapshots=0 is not allowed"),
    (["inject_fault=bogus"], "inject_fault='bogus' is not allowed; allowed: one of"),
    (["model.reorder_every=-1"], "model.reorder_every=-1 is not allowed"),
    (["model.shifting=-2"], "model.shifting=-2.0 is not allowed; allowed: a finite number >= 0.0"),
    (["scenario.n_partcles=5"], "n_partcles"),
    (["model.h_over_dx=abc"], "model.h_over_dx"),
    (["model.h_over_dx=0"], "model.h_over_dx=0.0 is not allowed; allowed: a finite number > 0"),
    (["model.timestep=fixed", "model.dt=-1"], "model.dt=-1.0 is not allowed; allowed: a finite number >= 0.0"),
    (["model.density=summation"], "model.integrator='verlet' is not allowed; allowed: one of ['leapfrog', "
                                  "'paper', 'symplectic_euler'] with model.density=summation"),
    (["model=paper", "model.integrator=verlet"], "model.integrator='verlet' is not allowed"),
    (["model.delta_hydrostatic=true"], "model.delta_hydrostatic=True is not allowed; allowed: false with "
                                       "model.delta_gradient=true"),
    # Values that ran and crashed (MemoryError, OverflowError, SystemError, ENAMETOOLONG) or ran
    # something else than asked (2 particles) on ebc35c3: refused before any compute.
    (["scenario.spacing=1e-4"], "scenario.spacing=0.0001 is not allowed; allowed: a case of at most"),
    (["scenario.spacing=10"], "scenario.spacing=10.0 is not allowed; allowed: at most 0.125"),
    (["scenario.output_every=1e-9"], "scenario.output_every=1e-09 is not allowed; allowed: at least scenario.duration / 100,000"),
    (["snapshots=1000000000"], "snapshots=1000000000 is not allowed; allowed: 1 to 121"),
    (["scenario.duration=1e308"], "scenario.duration=1e+308 is not allowed; allowed: at most 10000"),
    (["scenario.tank_width=inf"], "scenario.tank_width=inf is not allowed; allowed: a finite number > 0"),
    (["scenario.tank_width=-1"], "scenario.tank_width=-1.0 is not allowed; allowed: a finite number > 0"),
    (["model.eos=ideal_gas"], "model.gas_k=0.0 is not allowed; allowed: a stiffness > 0 with model.eos=ideal_gas"),
    (["scenario.n_particles=3"], "scenario.n_particles=3 is not allowed; allowed: an integer from 4"),
]


@pytest.mark.parametrize("overrides, message", CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_input_one_line(overrides, message, tmp_path):
    r = sphsweep("+scenario=dam", *overrides, f"hydra.run.dir={tmp_path}")
    assert r.returncode != 0
    err = r.stderr.strip()
    assert message in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "diagnostics.nc").exists()


def test_emitter_outside_the_tank(tmp_path):
    r = sphsweep("+scenario=single_stream", "scenario.nozzle_x=1.5", f"hydra.run.dir={tmp_path}")
    assert r.returncode == 2
    assert "scenario.nozzle_x=1.5 is not allowed; allowed: inside the tank" in r.stderr


@pytest.mark.parametrize("overrides, message", [
    (["+scenario=single_stream", "scenario.nozzle_y=5"], "scenario.nozzle_y=5.0 is not allowed; allowed: inside the tank"),
    (["+scenario=multi_stream", "scenario.start=[0.0]"], "scenario.nozzle_x=[0.2, 0.5, 0.8] is not allowed; allowed: as many entries"),
    (["+scenario=nope"], "nope"),
    (["+scenario=taylor_green", "scenario.jitter=0.5"],
     "scenario.jitter=0.5 is not allowed; allowed: a number in [0, 0.5) (particle spacings)"),
])
def test_bad_scene_input(overrides, message, tmp_path):
    r = sphsweep(*overrides, f"hydra.run.dir={tmp_path}")
    assert r.returncode != 0
    assert message in r.stderr, r.stderr


def test_output_folder_that_is_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    for key in ("hydra.run.dir", "hydra.sweep.dir"):
        r = sphsweep("+scenario=dam", f"{key}={f}", *(["-m"] if "sweep" in key else []))
        assert r.returncode == 2
        assert r.stderr.strip() == (f"sphsweep: error: {key}={str(f)!r} is not allowed; "
                                    "allowed: a folder (that one is a file)")


def test_many_long_overrides_make_a_short_folder_name(tmp_path):
    # ebc35c3: ENAMETOOLONG from Hydra's mkdir. Now a case name over 200 bytes is cut and ends
    # with a hash of the whole (app/main.py: case_name); the case is refused here for another
    # reason only after its folder was made, so the run's cost is the start-up.
    many = [f"model.{k}={v}" for k, v in (("cfl", 0.1250000001), ("visc_number", 0.03125000001),
                                          ("force_number", 0.1770000001), ("gamma", 7.000000001),
                                          ("av_alpha", 0.0200000001), ("delta", 0.1000000001),
                                          ("wall_repulsion", 0.1000000001), ("guard_energy", 2.000000001),
                                          ("guard_density", 0.3000000001), ("c0_factor", 10.00000001))]
    r = sphsweep("+scenario=dam", *many, "scenario.n_particles=3", f"hydra.sweep.dir={tmp_path}", "-m")
    assert "scenario.n_particles=3 is not allowed" in r.stderr, r.stderr[-2000:]
    assert "Traceback" not in r.stderr and "File name too long" not in r.stderr
    names = [p.name for p in (tmp_path / "dam").iterdir()]
    assert len(names) == 1 and len(names[0].encode()) <= 200, names
