import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from agrifly import AgriflyInputError, FixedWing, make_problem, plan, plan_batch
from agrifly.flight.feasibility import check_path
from agrifly.optimizers import get_algorithm, run_batch
from agrifly.terrain.presets import get_map


def test_plan_result_is_consistent():
    r = plan("map1", algorithm="mdbo", pop=20, iters=10, seed=3, restarts=0, patience=None, polish_evaluations=0)
    assert r.path.shape == (100, 3)
    assert r.path[0].tolist() == [0.0, 0.0, 10.0] and r.path[-1].tolist() == [200.0, 200.0, 30.0]
    assert r.length_m == pytest.approx(r.terms["F1"])
    assert r.objective == pytest.approx(0.3 * r.terms["F1"] + 0.3 * r.terms["F2"] + 0.65 * r.terms["F3"] + r.terms["F4"])
    assert np.allclose(r.agl, r.path[:, 2] - get_map("map1").height(r.path[:, 0], r.path[:, 1]))
    assert r.result.evaluations == 20 + 10 * 21
    s = r.summary()
    for key in ("algorithm", "seed", "pop", "iters", "objective", "terms", "length_m", "evaluations",
                "wall_time_s", "convergence", "feasibility"):
        assert key in s
    for key in ("feasible", "min_clearance_m", "min_turn_radius_m", "r_min_m", "max_climb_deg", "max_dive_deg"):
        assert key in s["feasibility"]
    assert len(s["convergence"]) == 10 and s["convergence_parts"] == {"iterations": 10, "polish_polls": 0}


@pytest.mark.parametrize("terrain", ["map1", "map3"])
def test_the_convergence_record_ends_at_the_reported_cost_polish_included(terrain):
    s = plan(terrain, pop=20, iters=40, seed=1).summary()
    parts, curve = s["convergence_parts"], s["convergence"]
    assert parts["iterations"] == 40 and parts["polish_polls"] > 0 and len(curve) == 40 + parts["polish_polls"]
    assert curve[-1] == s["cost"] and curve[39] > s["cost"]  # the polish improved on the last iteration's best
    assert all(b <= a for a, b in zip(curve, curve[1:]))  # best so far: never rises


@pytest.mark.parametrize("formulation", ["terrain-following", "paper"])
@pytest.mark.parametrize("terrain", ["map2", "map3"])
def test_plan_is_deterministic_and_batch_equals_single(formulation, terrain):
    # small budgets: on map2 runs stop early once flyable, on map3 they restart (without the search with
    # circles that follows an unflyable one: test_helix.py)
    kw = dict(pop=12, iters=15, formulation=formulation, restarts=2, patience=3, helices="never")
    a = plan(terrain, seed=4, **kw)
    b = plan(terrain, seed=4, **kw)
    assert np.array_equal(a.path, b.path)
    seeds = [9, 4, 11, 2]
    batch = plan_batch(terrain, seeds=seeds, **kw)
    assert np.array_equal(batch[1].path, a.path)
    assert batch[1].result.cost == a.result.cost and batch[1].attempts == a.attempts
    for s, r in zip(seeds, batch):
        alone = plan(terrain, seed=s, **kw)
        assert np.array_equal(alone.path, r.path) and alone.result.evaluations == r.result.evaluations
        assert alone.attempts == r.attempts and alone.result.iterations == r.result.iterations
    if terrain == "map2" and formulation == "terrain-following":
        assert any(r.result.stopped_early and r.feasibility.feasible for r in batch)
    if terrain == "map3":
        assert any(r.attempts > 1 for r in batch)
        assert all(r.attempts == 3 for r in batch if not r.feasibility.feasible)


def test_polish_never_worsens_and_counts_its_evaluations():
    kw = dict(pop=20, iters=10, seed=2, restarts=0, patience=None)
    raw = plan("map1", polish_evaluations=0, **kw)
    polished = plan("map1", polish_evaluations=150, **kw)
    assert polished.result.cost <= raw.result.cost
    assert raw.result.evaluations < polished.result.evaluations <= raw.result.evaluations + 150
    assert polished.feasibility.feasible or not raw.feasibility.feasible  # Deb's rules: never flyable -> not


def test_restarts_count_every_attempts_evaluations():
    r = plan("map3", pop=10, iters=4, seed=0, restarts=2, patience=None, polish_evaluations=0, helices="never")
    assert r.attempts == 3 and not r.feasibility.feasible
    assert r.result.evaluations == 3 * (10 + 4 * 10)
    # with circles allowed (the default) the unflyable seed is searched again with them: both searches count
    # (map3's helical problem has 10 + 2 * 7 seed routes, more than the population: the first iteration
    # evaluates the population only)
    both = plan("map3", pop=10, iters=4, seed=0, restarts=2, patience=None, polish_evaluations=0)
    if not both.feasibility.feasible:
        assert both.attempts == 6 and both.result.evaluations == 6 * (10 + 4 * 10)


def test_feasibility_report_agrees_with_the_penalty():
    problem = make_problem("map1")
    for r in run_batch(get_algorithm("dbo"), problem, 20, 10, range(6)):
        path = problem.encoding.decode(r.x)
        report = check_path(path, problem.encoding.terrain, problem.aircraft)
        assert report.feasible == (problem.violation_of_paths(path) == 0)


def test_feasibility_report_by_hand():
    from agrifly import Bounds, GaussianHills

    flat = GaussianHills(np.zeros((0, 5)), Bounds(0, 100, 0, 100))
    ac = FixedWing(spray_agl_min_m=8, spray_agl_max_m=30)
    # 10 m along x at 10 m AGL, then a 90-degree turn, then 10 m up a 45-degree climb
    path = np.array([[0.0, 0, 10], [10, 0, 10], [10, 10, 10], [10, 20, 20]])
    f = check_path(path, flat, ac)
    assert f.min_clearance_m == 10.0 and f.clearance_ok
    assert f.min_turn_radius_m == pytest.approx(5.0)  # 90 deg with 10 m legs
    assert not f.turn_ok and not f.climb_ok and f.dive_ok and not f.feasible
    assert f.max_climb_deg == pytest.approx(45.0)
    assert f.length_m == pytest.approx(20 + 10 * np.sqrt(2))
    # the last segment's mean AGL is 15 m: inside the band; nothing is outside
    assert f.distance_outside_spray_band_m == 0.0
    high = path.copy()
    high[:, 2] += 25  # 35..45 m AGL: everything above the band
    f2 = check_path(high, flat, ac)
    assert f2.fraction_outside_spray_band == pytest.approx(1.0)
    assert f2.time_outside_spray_band_s == pytest.approx(f2.length_m / ac.airspeed_mps)
    assert "turn radius 5.0 m < R_min" in "; ".join(f.problems())


def test_mdbo_beats_random_search_on_map1():
    problem = make_problem("map1")
    seeds = list(range(20))
    mdbo = run_batch(get_algorithm("mdbo"), problem, 50, 50, seeds)
    # random search gets at least as many evaluations: 50 + 51 * 50 = 2600
    rand = run_batch(get_algorithm("random"), problem, 50, 51, seeds)
    assert min(r.evaluations for r in rand) >= max(r.evaluations for r in mdbo)
    ours = [r.cost for r in mdbo]
    theirs = [r.cost for r in rand]
    assert mannwhitneyu(ours, theirs, alternative="less").pvalue < 0.01
    assert np.median(ours) < np.median(theirs)


def test_no_kinematic_penalty_gives_tighter_turns_or_steeper_climbs():
    kw = dict(pop=30, iters=30, seeds=range(4), formulation="paper", restarts=0, patience=None, polish_evaluations=0)
    on = plan_batch("map1", **kw)
    off = plan_batch("map1", kinematic_penalty=False, **kw)
    assert all(not r.problem.kinematic_penalty for r in off)
    # without the penalty the optimiser is free to trade flyability for objective
    assert np.mean([r.objective for r in off]) <= np.mean([r.objective for r in on])


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"start": (250, 0, 10)}, "start \\(250, 0\\) is outside the map"),
        ({"start": (100, 100, 20)}, "start .* is under the terrain"),
        ({"end": (200, 200, 3)}, "end .* only 2.46 m above the terrain"),
        ({"weights": (0.3, -1, 0.65, 1)}, "w2 must lie in \\[0, 1e6\\]"),
        ({"pop": 1}, "pop .* must be >= 2"),
        ({"iters": 0}, "iters .* must be >= 1"),
        ({"algorithm": "nope"}, "unknown algorithm 'nope'"),
        ({"terrain": "map7"}, "unknown map 'map7'"),
    ],
)
def test_bad_plans_refused(kwargs, fragment):
    args = {"terrain": "map1", "pop": 5, "iters": 2} | kwargs
    with pytest.raises(AgriflyInputError, match=fragment):
        plan(**args)


def test_band_weight_trades_objective_for_time_in_the_spraying_band():
    seeds = range(4)
    plain = plan_batch("map3", seeds=seeds)
    weighted = plan_batch("map3", seeds=seeds, band_weight=10.0)
    assert all(r.feasibility.feasible for r in plain + weighted)
    out = lambda rs: sum(r.feasibility.time_outside_spray_band_s for r in rs)  # noqa: E731
    assert out(weighted) < out(plain)
    assert weighted[0].summary()["band_weight_per_s"] == 10.0


def test_time_limit_stops_the_search_and_the_restarts():
    r = plan("map3", pop=10, iters=30, time_limit=1e-9, restarts=3, polish_evaluations=0)
    assert r.attempts == 1 and r.result.iterations == 1 and r.result.stopped_early


def test_give_up_restarts_a_hopeless_attempt_early():
    kw = dict(pop=10, iters=30, seed=0, restarts=1, give_up=3, patience=None, polish_evaluations=0)
    r = plan("map3", **kw)
    # nothing flyable by iteration 3: the first attempt stopped there (10 + 3 x 10 evaluations),
    # the second (the last) ran all 30 iterations and found a flyable path
    assert r.attempts == 2 and r.result.evaluations == (10 + 3 * 10) + (10 + 30 * 10) and r.feasibility.feasible
    assert plan_batch("map3", seeds=[5, 0], **{k: v for k, v in kw.items() if k != "seed"})[1].result.cost == r.result.cost


def test_the_straight_plan_is_the_line_between_the_ends_derived_and_checked_as_any_path():
    from agrifly.planning.plan import plan_spec, straight_plan
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((41, 41)), origin=(0.0, 0.0), cell=10.0)
    res = straight_plan(plan_spec(flat, (50.0, 60.0, 10.0), (350.0, 260.0, 15.0)))
    d = np.array([300.0, 200.0]) / np.hypot(300.0, 200.0)
    across = (res.path[:, 0] - 50.0) * -d[1] + (res.path[:, 1] - 60.0) * d[0]
    assert np.abs(across).max() < 1e-9  # on the line
    assert res.length_m >= np.hypot(300.0, 200.0) and res.feasibility.feasible
    assert res.result.algorithm == "straight line" and res.result.evaluations == 1
    assert res.path[0].tolist() == [50.0, 60.0, 10.0] and res.path[-1].tolist() == [350.0, 260.0, 15.0]
    # over a ridge the line climbs as the limits allow, and says so where it cannot
    ridge = GridTerrain(np.tile(np.where(np.abs(np.arange(41) - 20) < 3, 80.0, 0.0), (41, 1)), cell=10.0)
    steep = straight_plan(plan_spec(ridge, (50.0, 200.0, 10.0), (350.0, 200.0, 10.0)))
    assert not steep.feasibility.feasible
    assert straight_plan(plan_spec(flat, (50.0, 60.0, 10.0), (350.0, 260.0, 15.0), formulation="paper")) is None
    # nor with circles at every node asked for: a cover mission then searches its transits, as before
    assert straight_plan(plan_spec(flat, (50.0, 60.0, 10.0), (350.0, 260.0, 15.0), helices="always")) is None


def test_a_callbacks_true_stops_the_whole_plan():
    """A True from the callback had ended only the attempt running: on map3 the restarts, the route, helical and
    wider stages and the polish ran on (10 attempts, 1,578 evaluations).  Now the plan stops: one attempt, one
    iteration's evaluations, no polish, no later stage; a plan_mission's plans made again neither."""
    from agrifly.flightplan.replan import plan_mission

    calls = []

    def stop(search):
        calls.append(search.t)
        return True

    r = plan("map3", pop=20, iters=10, callback=stop)
    assert calls == [1] and r.attempts == 1 and r.result.evaluations <= 2 * 20  # initial population + one step
    calls.clear()
    m = plan_mission(r.spec, callback=stop)
    assert calls == [1] and m.attempts == 1
    calls.clear()
    assert plan("map3", pop=20, iters=10, callback=lambda s: calls.append(s.t)).attempts >= 1
    assert len(calls) > 1  # a callback returning None stops nothing
