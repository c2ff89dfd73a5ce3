import json

import pytest

from agrifly.cli import main
from agrifly.optimizers.bench import derive_seed, run_bench
from support import with_flags


def test_bench_json_records(capsys):
    assert main(["bench", "--function", "F1,F9", "--algorithm", "mdbo,pso", "--runs", "2", "--pop", "6",
                 "--iters", "5", "--seed", "3", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert len(records) == 2 * 2 * 2
    assert {r["function"] for r in records} == {"F1", "F9"}
    assert {r["seed"] for r in records} == {derive_seed(3, 0), derive_seed(3, 1)}
    for r in records:
        assert set(r) == {"function", "algorithm", "seed", "best", "curve"}
        assert len(r["curve"]) == 5 and r["curve"][-1] == r["best"]


def test_bench_table(capsys):
    assert main(["bench", "--function", "F8", "--algorithm", "dbo", "--runs", "3", "--pop", "6", "--iters", "4"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("F8 Kowalik (D=4")
    assert "best" in out and "mean" in out and "std" in out and "dbo" in out


def test_bench_is_deterministic():
    a = run_bench("F4", "woa", runs=2, pop=6, iters=5, seed=1)
    b = run_bench("F4", "woa", runs=2, pop=6, iters=5, seed=1)
    assert [r.curve for r in a] == [r.curve for r in b]


def test_derived_seeds_do_not_overlap_between_bases():
    assert {derive_seed(0, k) for k in range(10)}.isdisjoint({derive_seed(1, k) for k in range(10)})


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--function", "F10"], "unknown function 'F10'"),
        (["--algorithm", "xyz"], "unknown algorithm 'xyz'"),
        (["--pop", "1"], "pop (population size) must be >= 2, got 1"),
        (["--iters", "0"], "iters (iterations) must be >= 1, got 0"),
        (["--runs", "0"], "runs must be >= 1, got 0"),
    ],
)
def test_bench_bad_input(capsys, args, fragment):
    assert main(["bench", *with_flags(["--runs", "1", "--iters", "1"], args)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]
