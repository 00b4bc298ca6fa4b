"""The one validation: ranges, grid limits and cross-parameter checks shared by API and CLI."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from underact import validation
from underact.design import GraspObject, HandDesign
from underact.errors import InvalidParameterError
from underact.parameters import dollar_howe_2011 as dh
from underact.simulate import simulate
from underact.sweep import sweep
from underact.units import HandHardware


def test_ranges_admit_the_paper_and_the_reproduce_grids():
    """Every value of the paper's parameter set and grids passes its limit."""
    lim = validation.LIMITS
    assert lim["object_radius"].ok(dh.RADII).all() and lim["object_radius"].ok(dh.FIGURE_RADII).all()
    assert lim["object_offset"].ok(dh.offsets()).all()
    assert lim["torque_ratio"].ok(dh.TORQUE_RATIOS).all()
    assert lim["travel"].ok(np.array(dh.TRAVEL_FIG13))
    assert lim["sigma"].ok(np.array(dh.SIGMAS)).all()
    assert validation.check_targets(dh.TARGETS, validation.hand_reach(*dh.REST_ANGLES_DEG)).size == 18
    HandDesign()  # paper defaults: rest angles, k_s, mu, force limit, k_r
    HandHardware()


def test_limit_messages_name_the_argument_and_range():
    with pytest.raises(InvalidParameterError, match=r"^object_radius = 1e-300 is invalid: must be a "
                                                    r"finite number in \[0\.001, 2\) l$"):
        GraspObject(1e-300)
    with pytest.raises(InvalidParameterError, match=r"^friction = 1e\+100 .* \[0, 10\]$"):
        HandDesign(friction=1e100)


def test_rest_angles_one_rule():
    """(100, 0.5): phi1 past 90 deg; (89, 89): the fingertip at x = cos 89 + cos 178 = -0.982 l."""
    with pytest.raises(InvalidParameterError, match="phi1"):
        validation.check_rest_angles(100, 0.5)
    with pytest.raises(InvalidParameterError, match=r"-0\.982"):
        validation.check_rest_angles(89, 89)
    assert validation.tip_x(25, 45) == pytest.approx(math.cos(math.radians(25)) + math.cos(math.radians(70)))
    assert validation.check_rest_angles("25", "0") == (25.0, 0.0)


def test_parse_grid_refuses_huge_ranges_before_allocating():
    start = time.perf_counter()
    with pytest.raises(InvalidParameterError, match="8e\\+11") as err:
        validation.parse_grid("0.1:0.9:1e-12", "--radius")
    assert "TiB of memory" in str(err.value) and time.perf_counter() - start < 1
    with pytest.raises(InvalidParameterError):
        validation.parse_grid("1:2:5e-324")
    np.testing.assert_array_equal(validation.parse_grid("0.1:0.3:0.1"), [0.1, 0.2, 0.3])


def test_estimate_follows_the_stated_costs():
    """1e9 grasps at 2 us and 19 bytes each: 2000 s = 33.3 min on one core, 17.7 GiB;
    under the contact engine at 50 us: 50,000 s = 13.9 h."""
    text = validation.estimate(1e9)
    assert "33.3 min on 1 core" in text and "17.7 GiB" in text
    assert "16.7 min on 2 cores" in validation.estimate(1e9, jobs=2)
    assert "13.9 h on 1 core" in validation.estimate(1e9, mechanics="contacts")


def test_sweep_checks_across_parameters():
    with pytest.raises(InvalidParameterError, match="^travel"):
        sweep(0.5, [0.0, 0.1], 1.0, scenario="2", travel=0.05)
    with pytest.raises(InvalidParameterError, match="^r = 1.3"):
        sweep([0.5, 1.3], [0.0, 0.1], 1.0)
    with pytest.raises(InvalidParameterError, match="^dask_address"):
        sweep(0.5, [0.0, 0.1], 1.0, dask_address="tcp://127.0.0.1:1")
    ds = sweep(0.5, [0.0, 0.1], 1.0, scenario="1a", travel=[0.0, 0.05], progress=False)
    assert ds.sizes["travel"] == 2


def test_jobs_are_capped_to_the_cores():
    cores = validation.available_cores()
    assert validation.check_jobs(None) == (cores, None)
    assert validation.check_jobs(cores + 1)[0] == cores
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(InvalidParameterError, match="^jobs"):
            validation.check_jobs(bad)
    with pytest.warns(UserWarning, match="capped"):
        sweep(0.5, [0.0, 0.1], 1.0, jobs=cores + 1, progress=False)


def test_simulate_refuses_unknown_mechanics_and_chain_options_under_the_engine():
    with pytest.raises(InvalidParameterError, match="^mechanics = 'newton'"):
        simulate(HandDesign(), GraspObject(0.5), mechanics="newton")
    with pytest.raises(InvalidParameterError, match="^side_contact = 'wrap'"):
        simulate(HandDesign(), GraspObject(0.5), mechanics="contacts", side_contact="wrap")
    assert simulate(HandDesign(), GraspObject(0.5), mechanics="paper").to_dict()["parameters"]["mechanics"] == "paper"


def test_hardware_refuses_zero():
    for name in ("link_length", "proximal_stiffness", "distal_stiffness", "skin_stiffness"):
        with pytest.raises(InvalidParameterError, match=f"^{name}"):
            HandHardware(**{name: 0.0})


def test_flags_of_api_names():
    assert validation.flag_for("object_radius") == "--radius"
    assert validation.flag_for("rest_angles") == "--rest-angles"
    assert validation.flag_for("rest_proximal/rest_distal") == "--rest-angles"
    assert validation.flag_for("x_t") == "--targets"
    assert validation.flag_for("torque_ratio") == "--torque-ratio"
