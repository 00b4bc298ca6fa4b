"""Design search: known optima, the best of every coarse point, determinism and bad bounds."""

from __future__ import annotations

import json

import numpy as np
import pytest

from underact.design import Finger, Hand
from underact.errors import InvalidParameterError
from underact.objectset import ObjectSet, set_quality
from underact.optimize import (
    PAPER_DESIGN,
    DesignSpace,
    landscape_slice,
    optimise,
    pairs,
)

#: Only the torque ratio free; the rest the paper's.
PAPER_FINGER = {"rest_proximal": 25.0, "rest_distal": 45.0, "link_ratio": 1.0}


def _brute(ratios, r, sigma):
    return np.array([set_quality(Hand.symmetric(Finger(torque_ratios=(t,))), r, sigma).value
                     for t in ratios])


def test_boundary_optimum_with_good_sensing():
    """sigma/l = 0.05, r/l = 0.5: the range always covers the error, and the force falls with the
    torque ratio (Section 3.1), so Q rises across [0.5, 1.5] (brute force, step 0.05): the best
    design is the upper bound."""
    ratios = np.round(np.arange(0.5, 1.5001, 0.05), 10)
    brute = _brute(ratios, 0.5, 0.05)
    assert np.all(np.diff(brute) > 0)
    res = optimise(DesignSpace(torque_ratio=(0.5, 1.5), **PAPER_FINGER), [0.5], 0.05, coarse=8, refine=16)
    assert res.design["torque_ratio"] == 1.5
    assert res.quality.value == pytest.approx(brute[-1], rel=1e-12)


def test_interior_optimum_before_the_range_collapses():
    """sigma/l = 0.3, r/l = 0.5: Q rises with the torque ratio until, just above 0.98, the range
    from the centre shrinks (0.2430 at 0.98 on a 0.02 grid, 0.1466 at 1.0). The search finds that
    edge: at least the grid's best, between 0.98 and 1.0."""
    ratios = np.round(np.arange(0.6, 1.2001, 0.02), 10)
    brute = _brute(ratios, 0.5, 0.3)
    k = int(np.argmax(brute))
    assert ratios[k] == 0.98 and brute[k] == pytest.approx(0.2430, abs=1e-4)
    res = optimise(DesignSpace(torque_ratio=(0.6, 1.2), **PAPER_FINGER), [0.5], 0.3, coarse=16, refine=24)
    assert res.quality.value >= brute[k]
    assert 0.98 <= res.design["torque_ratio"] < 1.0


@pytest.fixture(scope="module")
def search():
    space = DesignSpace(torque_ratio=(0.5, 2.0), rest_proximal=(15, 40), rest_distal=45.0,
                        link_ratio=1.0)
    return space, optimise(space, ObjectSet([0.4, 0.7], [1, 2]), 0.3, seed=3, coarse=16, refine=16)


def test_best_of_every_point_and_the_paper(search):
    space, res = search
    coarse = [e for e in res.evaluations if e.stage == "coarse"]
    assert len(coarse) == 16 and {e.stage for e in res.evaluations} == {"paper", "coarse", "refine"}
    assert all(res.quality.value >= e.value for e in res.evaluations)
    assert space.contains(PAPER_DESIGN) and res.quality.value >= res.paper.value
    assert res.evaluations[0].stage == "paper" and res.paper.value == res.evaluations[0].value
    # the reported quality is the best design's, recomputed independently
    again = set_quality(space.hand(res.design), ObjectSet([0.4, 0.7], [1, 2]), 0.3)
    assert again.value == res.quality.value == res.best.value
    assert res.paper.value == set_quality(Hand(), ObjectSet([0.4, 0.7], [1, 2]), 0.3).value
    assert all(space.contains(e.design) for e in res.evaluations[1:])


def test_deterministic_for_a_seed(search):
    space, res = search
    again = optimise(space, ObjectSet([0.4, 0.7], [1, 2]), 0.3, seed=3, coarse=16, refine=16)
    assert [e.design for e in again.evaluations] == [e.design for e in res.evaluations]
    assert again.quality.value == res.quality.value
    other = optimise(space, ObjectSet([0.4, 0.7], [1, 2]), 0.3, seed=4, coarse=16, refine=0)
    assert other.evaluations[1].design != res.evaluations[1].design


def test_processes_give_the_serial_result(search):
    space, res = search
    par = optimise(space, ObjectSet([0.4, 0.7], [1, 2]), 0.3, seed=3, coarse=16, refine=16,
                   jobs=2, backend="process")
    assert [(e.design, e.value) for e in par.evaluations] == [(e.design, e.value) for e in res.evaluations]


def test_result_record(search):
    _, res = search
    d = json.loads(json.dumps(res.to_dict()))
    assert d["underact_version"] and d["parameters"]["seed"] == 3
    assert d["parameters"]["space"]["torque_ratio"] == [0.5, 2.0]
    assert len(d["evaluations"]) == len(res.evaluations)
    assert d["best"]["quality"]["value"] == res.quality.value
    text = res.summary()
    assert "tau_r/k_r" in text and "paper" in text and "fixed" in text


def test_space_maps_the_unit_cube_and_builds_the_hand():
    space = DesignSpace(torque_ratio=(0.5, 1.5), rest_proximal=20.0, rest_distal=(30, 60),
                        stiffness_ratio=2.0, link_ratio=0.8, palm_width=(0.0, 0.4), target=0.1)
    assert space.free == ("torque_ratio", "rest_distal", "palm_width")
    d = space.design([0.5, 0.0, 1.0])
    assert d == {"torque_ratio": 1.0, "rest_proximal": 20.0, "rest_distal": 30.0,
                 "stiffness_ratio": 2.0, "link_ratio": 0.8, "palm_width": 0.4, "target": 0.1}
    np.testing.assert_allclose(space.unit(d), [0.5, 0.0, 1.0])
    hand = space.hand(d)
    f = hand.fingers[0]
    assert hand.symmetric_hand and hand.palm_width == 0.4
    assert f.rest_angles == (20.0, 30.0) and f.link_lengths == (1.0, 0.8)
    assert f.stiffnesses == (1.0, 2.0) and f.torque_ratios == (1.0,)


def test_no_free_variable_evaluates_the_one_design():
    space = DesignSpace(torque_ratio=1.2, rest_proximal=25.0, rest_distal=45.0, link_ratio=1.0)
    res = optimise(space, [0.5], 0.3, coarse=4)
    assert [e.stage for e in res.evaluations] == ["paper", "coarse"]
    assert res.design["torque_ratio"] == 1.2


def test_infeasible_designs_score_zero():
    """Rest angles 55-89/40-89 deg: where cos(phi1) + cos(phi1 + phi2) < 0 the fingers cross;
    those designs are infeasible with value 0, and the best is a feasible one."""
    space = DesignSpace(torque_ratio=1.0, rest_proximal=(55, 89), rest_distal=(40, 89), link_ratio=1.0)
    res = optimise(space, [0.5], 0.3, coarse=8, refine=0)
    infeasible = [e for e in res.evaluations if not e.feasible]
    assert infeasible and all(e.value == 0 and "cross" in e.note for e in infeasible)
    assert res.best.feasible and res.best.stage == "coarse"
    assert not any("no feasible" in n for n in res.notes)


def test_a_space_without_a_feasible_design_is_refused():
    """Rest angles 80-89/80-89 deg: every hand's fingers cross. There is no best design, so the
    search raises naming the space (it listed 80/100 deg as "best" with the paper's Q)."""
    space = DesignSpace(torque_ratio=1.0, rest_proximal=(80, 89), rest_distal=(80, 89), link_ratio=1.0)
    with pytest.raises(InvalidParameterError) as info:
        optimise(space, [0.5], 0.3, coarse=4, refine=4)
    assert info.value.name == "space" and "phi1 80:89, phi2 80:89" in info.value.value
    assert "all 4 designs evaluated are infeasible" in info.value.allowed and "cross" in info.value.allowed


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"torque_ratio": (3.0, 0.2)}, "torque_ratio"), ({"torque_ratio": (0.0, 2.0)}, "torque_ratio"),
    ({"rest_proximal": (0.0, 30.0)}, "rest_proximal"), ({"rest_distal": (10, 200)}, "rest_distal"),
    ({"stiffness_ratio": (1, float("nan"))}, "stiffness_ratio"), ({"link_ratio": (0.01, 1)}, "link_ratio"),
    ({"palm_width": (-1, 1)}, "palm_width"), ({"target": (0, 3)}, "target"),
    ({"torque_ratio": (1, 2, 3)}, "torque_ratio"), ({"torque_ratio": "1:2"}, "torque_ratio")])
def test_bad_bounds_name_the_parameter(kwargs, name):
    with pytest.raises(InvalidParameterError, match=f"^{name} "):
        DesignSpace(**kwargs)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"seed": -1}, "seed"), ({"coarse": 0}, "coarse"), ({"refine": -1}, "refine"),
    ({"method": "BFGS"}, "method"), ({"sigma": 0}, "sigma"), ({"x_c_step": 1.0}, "x_c_step"),
    ({"range_weight": 2.0}, "range_weight"), ({"scenario": "9"}, "scenario")])
def test_bad_arguments_name_the_parameter(kwargs, name):
    args = {"sigma": 0.3, **kwargs}
    with pytest.raises(InvalidParameterError, match=f"^{name} "):
        optimise(DesignSpace(), [0.5], args.pop("sigma"), **args)


def test_landscape_slice(search):
    space, res = search
    assert pairs(space) == [("torque_ratio", "rest_proximal")]
    xs, ys, values = landscape_slice(res, "torque_ratio", "rest_proximal", 3)
    np.testing.assert_allclose(xs, [0.5, 1.25, 2.0])
    np.testing.assert_allclose(ys, [15, 27.5, 40])
    design = {**res.design, "torque_ratio": 2.0, "rest_proximal": 15.0}
    assert values[0, 2] == set_quality(space.hand(design), ObjectSet([0.4, 0.7], [1, 2]), 0.3).value
    with pytest.raises(InvalidParameterError, match="^pair "):
        landscape_slice(res, "torque_ratio", "link_ratio")


def test_landscape_figure(search):
    """One panel per pair of free variables; the best design starred where the result says."""
    import matplotlib.pyplot as plt

    from underact.figures.design import landscape

    space, res = search
    xs, ys, values = landscape_slice(res, "torque_ratio", "rest_proximal", 3)
    fig = landscape(res, slices={("torque_ratio", "rest_proximal"): (xs, ys, values)})
    panels = [a for a in fig.axes if a.get_visible() and a.get_label() != "<colorbar>"]
    assert len(panels) == 1
    star, cross = (tuple(c.get_offsets()[0]) for c in panels[0].collections[-2:])
    assert star == (res.design["torque_ratio"], res.design["rest_proximal"])
    assert cross == (1.0, 25.0)  # the paper's design
    wide = optimise(DesignSpace(link_ratio=1.0), [0.5], 0.3, coarse=8, refine=0)
    assert sum(a.get_visible() and a.get_xlabel() != "" for a in landscape(wide).axes) == 3
    one = optimise(DesignSpace(torque_ratio=(0.6, 1.2), **PAPER_FINGER), [0.5], 0.3, coarse=4, refine=0)
    fig2, ax = plt.subplots()
    assert landscape(one, ax=ax) is fig2 and ax.get_legend() is not None
    plt.close("all")


# --- Finger 2's own variables and initial designs ---------------------------------------------


def test_finger2_variables_are_tied_unless_given_bounds():
    from underact.optimize import FINGER2_VARIABLES, VARIABLES

    plain = DesignSpace()
    assert plain.symmetric and plain.variables == tuple(VARIABLES)
    assert not set(FINGER2_VARIABLES) & set(plain.to_dict())
    space = DesignSpace(torque_ratio2=(0.5, 2.0), rest_distal2=30.0, **PAPER_FINGER)
    assert not space.symmetric
    assert space.variables == (*VARIABLES, "torque_ratio2", "rest_distal2")
    assert space.free == ("torque_ratio", "torque_ratio2")
    assert space.to_dict()["torque_ratio2"] == [0.5, 2.0] and "link_ratio2" not in space.to_dict()
    d = space.design([0.0, 1.0])
    assert d["torque_ratio"] == 0.2 and d["torque_ratio2"] == 2.0 and d["rest_distal2"] == 30.0
    f1, f2 = space.hand(d).fingers
    assert f1.torque_ratios == (0.2,) and f1.rest_angles == (25.0, 45.0)
    assert f2.torque_ratios == (2.0,) and f2.rest_angles == (25.0, 30.0)
    assert f2.link_lengths == f1.link_lengths and f2.stiffnesses == f1.stiffnesses


def test_a_symmetric_design_in_an_asymmetric_space_is_the_symmetric_hand():
    """Finger-2 values left out take finger 1's: the hand, and so every quality, is the symmetric
    space's, bit for bit."""
    sym = DesignSpace(torque_ratio=(0.5, 2.0), rest_proximal=(15, 40), link_ratio=1.0)
    asym = DesignSpace(torque_ratio=(0.5, 2.0), rest_proximal=(15, 40), link_ratio=1.0,
                       torque_ratio2=(0.5, 2.0), rest_proximal2=(15, 40), rest_distal2=(10, 90))
    d = sym.design([0.3, 0.6, 0.2])
    full = asym.complete(d)
    assert full["torque_ratio2"] == d["torque_ratio"] and full["rest_distal2"] == d["rest_distal"]
    assert asym.hand(d) == asym.hand(full) == sym.hand(d) and asym.hand(d).symmetric_hand
    assert asym.contains(d) and np.allclose(asym.unit(d)[3:], asym.unit(full)[3:])
    objects = ObjectSet([0.4, 0.7])
    assert set_quality(asym.hand(d), objects, 0.3).value == set_quality(sym.hand(d), objects, 0.3).value
    with pytest.raises(InvalidParameterError, match="^design "):
        sym.complete(full)  # finger-2 values in a symmetric space
    with pytest.raises(InvalidParameterError, match="^design "):
        asym.complete({k: v for k, v in d.items() if k != "torque_ratio"})


def test_finger2_bounds_name_the_parameter():
    with pytest.raises(InvalidParameterError, match="^torque_ratio2 "):
        DesignSpace(torque_ratio2=(0.0, 2.0))
    with pytest.raises(InvalidParameterError, match="^rest_proximal2 "):
        DesignSpace(rest_proximal2=95.0)


def test_initial_designs_are_evaluated_first_and_can_start_the_refinement():
    space = DesignSpace(torque_ratio=(0.5, 2.0), rest_distal2=(20.0, 70.0), **PAPER_FINGER)
    start = {**PAPER_DESIGN, "torque_ratio": 1.7}
    res = optimise(space, [0.5], 0.3, coarse=4, refine=6, initial=[start])
    first = res.evaluations[1]
    assert first.stage == "initial" and first.design["rest_distal2"] == 45.0
    assert first.value == set_quality(Hand.symmetric(Finger(torque_ratios=(1.7,))), 0.5, 0.3).value
    assert res.quality.value >= first.value
    assert [e.stage for e in res.evaluations[:6]] == ["paper", "initial"] + ["coarse"] * 4
    assert "finger 2" in res.summary()
    for bad in ([{**start, "torque_ratio": 5.0}], [{"torque_ratio": 1.0}], start):
        with pytest.raises(InvalidParameterError, match="^initial "):
            optimise(space, [0.5], 0.3, coarse=2, refine=0, initial=bad)


def test_landscape_of_an_asymmetric_search():
    import matplotlib.pyplot as plt

    from underact.figures.design import landscape

    space = DesignSpace(torque_ratio=(0.5, 2.0), torque_ratio2=(0.5, 2.0), **PAPER_FINGER)
    res = optimise(space, [0.5], 0.3, coarse=4, refine=0)
    panel = [a for a in landscape(res).axes if a.get_visible() and a.get_xlabel()][0]
    assert "finger 2" in panel.get_ylabel()
    assert tuple(panel.collections[-1].get_offsets()[0]) == (1.0, 1.0)  # the paper's design
    plt.close("all")


def test_designs_sharing_a_hand_share_its_runs():
    """Only the target free: every design is the same hand, so its runs (one per object) are
    simulated once and read by every other design; the values are those of searches without
    sharing (the same search with a fresh dict of runs per design gives them)."""
    space = DesignSpace(torque_ratio=1.0, **PAPER_FINGER, target=(-0.2, 0.2))
    objects = ObjectSet([0.4, 0.7])
    res = optimise(space, objects, 0.3, coarse=8, refine=0)
    one_hand = sum(o.grasps for o in res.paper.per_object)
    assert res.simulated == one_hand and res.grasps == len(res.evaluations) * one_hand
    for e in res.evaluations:
        alone = set_quality(Hand(), objects, 0.3, x_t=e.design["target"])
        assert e.value == alone.value


def test_searches_sharing_runs_give_the_values_of_separate_searches(search):
    """A dict of runs passed to two searches of other errors: the second simulates only the
    hands the first did not (its coarse sample is the same), and its result is bit for bit
    that of a search of its own."""
    space, _ = search
    objects = ObjectSet([0.4, 0.7], [1, 2])
    runs: dict = {}
    first = optimise(space, objects, 0.3, seed=3, coarse=16, refine=0, runs=runs)
    second = optimise(space, objects, 0.1, seed=3, coarse=16, refine=0, runs=runs)
    alone = optimise(space, objects, 0.1, seed=3, coarse=16, refine=0)
    assert first.simulated == first.grasps and second.simulated == 0
    assert [(e.design, e.value) for e in second.evaluations] == \
        [(e.design, e.value) for e in alone.evaluations]


def test_a_best_design_on_a_bound_is_said_and_recorded():
    """sigma/l = 0.05, r/l = 0.5: Q rises with the torque ratio to the upper bound 1.5
    (test_boundary_optimum_with_good_sensing), so the result names the variable and that bound
    in one line of its summary and in its record; an interior optimum has none."""
    res = optimise(DesignSpace(torque_ratio=(0.5, 1.5), **PAPER_FINGER), [0.5], 0.05, coarse=8,
                   refine=16)
    (b,) = res.on_bounds
    assert (b.name, b.side, b.bound) == ("torque_ratio", "upper", 1.5)
    lines = [ln for ln in res.summary().splitlines() if "search bound" in ln]
    assert lines == [b.line()] and "tau_r/k_r" in lines[0] and "torque_ratio 0.5:1.5" in lines[0]
    assert "--torque-ratio 0.5:1.5" in res.summary({"torque_ratio": "--torque-ratio"})
    d = json.loads(json.dumps(res.to_dict()))
    assert d["best"]["on_bounds"] == [{"variable": "torque_ratio", "symbol": "tau_r/k_r",
                                       "value": res.design["torque_ratio"], "side": "upper",
                                       "bound": 1.5, "bounds": [0.5, 1.5]}]
    assert d["warnings"] == lines
    inner = optimise(DesignSpace(torque_ratio=(0.6, 1.2), **PAPER_FINGER), [0.5], 0.3, coarse=16,
                     refine=24)
    lo, hi = inner.space.bounds["torque_ratio"]
    if lo + 1e-3 * (hi - lo) < inner.design["torque_ratio"] < hi - 1e-3 * (hi - lo):
        assert inner.on_bounds == () and "search bound" not in inner.summary()


def test_on_bounds_reads_only_free_variables_within_the_tolerance():
    """A fixed variable is never on a bound; a free one is within 1e-3 of its span of a bound,
    on the side it is near."""
    from underact.optimize import on_bounds

    space = DesignSpace(torque_ratio=(1.0, 2.0), rest_proximal=(10.0, 60.0), **{
        k: v for k, v in PAPER_FINGER.items() if k != "rest_proximal"})
    design = {**space.design([0.5, 0.5]), "torque_ratio": 1.0005, "rest_proximal": 59.9}
    (b,) = on_bounds(space, design)
    assert (b.name, b.side, b.bound) == ("torque_ratio", "lower", 1.0)
    assert on_bounds(space, {**design, "rest_proximal": 59.96})[1].side == "upper"


def test_dask_gives_the_serial_result(search):
    """The local Dask cluster of two workers evaluates the same designs to the same values."""
    pytest.importorskip("dask.distributed")
    space, res = search
    par = optimise(space, ObjectSet([0.4, 0.7], [1, 2]), 0.3, seed=3, coarse=16, refine=16,
                   jobs=2, backend="dask")
    assert [(e.design, e.value) for e in par.evaluations] == [(e.design, e.value) for e in res.evaluations]


def test_progress_off_a_terminal_is_plain_lines(capsys, monkeypatch):
    """With stderr not a terminal the search's progress is plain lines (no bar redrawn with
    carriage returns), one per design here with the interval set to 0, ending with "done";
    progress=False writes nothing."""
    from underact import progress

    monkeypatch.setattr(progress, "INTERVAL", 0.0)
    space = DesignSpace(torque_ratio=(0.6, 1.2), **PAPER_FINGER)
    optimise(space, [0.5], 0.3, coarse=4, refine=0, progress=None)
    lines = capsys.readouterr().err.splitlines()
    assert lines and all(ln.startswith("underact: design ") and "\r" not in ln for ln in lines)
    assert "5/5 designs" in lines[-1] and "done" in lines[-1]
    optimise(space, [0.5], 0.3, coarse=4, refine=0, progress=False)
    assert capsys.readouterr().err == ""
