"""The reproduction harness: quick end to end, resume, repair, executors, statistics."""


import numpy as np
import pytest

from agrifly.experiments import reproduce
from agrifly.experiments.configs import RunConfig, code_fingerprint, execute
from agrifly.experiments.report import Section
from agrifly.experiments.stats import describe, friedman_ranks, mark, ranksum, verdict
from agrifly.experiments.store import RunStore


@pytest.fixture(scope="module")
def quick_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    res = reproduce(out, quick=True, runs=3, only="table5,table8,constraints,terrain", jobs=1, progress=False)
    return out, res


def test_quick_end_to_end_writes_tables_figures_and_report(quick_dir):
    out, res = quick_dir
    for name in ("table5", "table8", "constraints"):
        assert (out / f"{name}.csv").exists() and (out / f"{name}.md").exists()
    for fig in ("fig1_terrain.png", "fig3_constraints.png", "fig9_paths.png", "fig10_convergence.png"):
        assert (out / fig).read_bytes()[:4] == b"\x89PNG"
    md = (out / "report.md").read_text()
    assert "Table 5" in md and "Friedman" in md and "MDBO has the best mean" in md
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "http" not in html.replace("http://www.w3.org", "")
    assert res["computed"] == 3 * (21 + 5 + 1)  # constraints shares its 'with' runs with table5's MDBO on map1
    header = (out / "table5.csv").read_text().splitlines()[0]
    assert header.startswith("map,algorithm,cost max,cost min,cost mean,cost std,feasible")


def test_a_quick_reproduction_only_indicates_its_verdicts(quick_dir):
    out, res = quick_dir
    verdicts = [b for s in res["sections"] for b in s.blocks if b[0] == "verdict"]
    assert verdicts and all(v[2].startswith("indicative (quick budget, 3 runs, not the paper's 30): ") for v in verdicts)
    assert "REPRODUCED" not in (out / "report.md").read_text() and "REPRODUCED" not in (out / "report.html").read_text()


def test_a_full_budget_verdict_decides():
    full, small = Section("t", "T"), Section("t", "T", indicative="10 runs, not the paper's 30")
    for s in (full, small):
        s.verdict("a claim", "reproduced", "3 of 3")
        s.verdict("another", "not reproduced", "0 of 3")
    assert [b[2] for b in full.blocks] == ["reproduced", "not reproduced"]
    assert [b[2] for b in small.blocks] == ["indicative (10 runs, not the paper's 30): holds",
                                            "indicative (10 runs, not the paper's 30): does not hold"]


def test_second_invocation_recomputes_nothing(quick_dir):
    out, _ = quick_dir
    before = (out / "table5.csv").read_text()
    res = reproduce(out, quick=True, runs=3, only="table5,table8,constraints", jobs=1, progress=False)
    assert res["computed"] == 0
    assert (out / "table5.csv").read_text() == before


def test_truncated_store_is_repaired_by_rerunning_only_the_broken_runs(tmp_path):
    reproduce(tmp_path, quick=True, runs=3, only="constraints", jobs=1, progress=False)
    files = sorted((tmp_path / "runs").glob("*.jsonl"))
    assert len(files) == 2
    text = files[0].read_text()
    files[0].write_text(text[: len(text) - 40])  # cut the last record short, as an interrupted write would
    lines = files[1].read_text().splitlines()
    lines[0] = lines[0].replace('"cost\\": ', '"cost\\": 1')  # damage one record's content (checksum fails)
    files[1].write_text("\n".join(lines) + "\n")
    before = (tmp_path / "constraints.csv").read_text()
    res = reproduce(tmp_path, quick=True, runs=3, only="constraints", jobs=1, progress=False)
    assert res["computed"] == 2 and res["broken_lines"] == 2
    assert (tmp_path / "constraints.csv").read_text() == before


def test_changed_budget_does_not_reuse_runs(tmp_path):
    cfg = RunConfig("bench", "dbo", 6, 4, "F1")
    store = RunStore(tmp_path, "code-a")
    store.append(cfg, execute(cfg, [0, 1]))
    assert set(store.load(cfg)) == {0, 1}
    assert store.load(RunConfig("bench", "dbo", 6, 5, "F1")) == {}  # other budget
    assert RunStore(tmp_path, "code-b").load(cfg) == {}  # other code
    assert len(code_fingerprint()) == 16


def test_results_do_not_depend_on_jobs_or_executor(tmp_path):
    a = reproduce(tmp_path / "one", quick=True, runs=4, only="table7", jobs=1, progress=False)
    b = reproduce(tmp_path / "two", quick=True, runs=4, only="table7", jobs=2, progress=False)
    assert (tmp_path / "one" / "table7.csv").read_text() == (tmp_path / "two" / "table7.csv").read_text()
    assert a["computed"] == b["computed"] == 4 * 15


def test_dask_local_cluster_gives_the_same_tables(tmp_path):
    pytest.importorskip("dask.distributed")
    reproduce(tmp_path / "local", quick=True, runs=3, only="table8", jobs=1, progress=False)
    reproduce(tmp_path / "dask", quick=True, runs=3, only="table8", jobs=2, executor="dask", progress=False)
    assert (tmp_path / "local" / "table8.csv").read_text() == (tmp_path / "dask" / "table8.csv").read_text()


def test_statistics_on_hand_made_samples():
    low, high = np.arange(10.0), np.arange(10.0) + 100
    p, m = mark(low, high)
    assert p < 1e-3 and m == "+"
    assert mark(high, low)[1] == "-"
    assert mark(low, low + 0.01)[1] == "="
    assert ranksum([1, 1, 1], [1, 1, 1]) == 1.0
    ranks, p = friedman_ranks({"a": {"x": 1, "y": 2, "z": 3}, "b": {"x": 1, "y": 3, "z": 2}, "c": {"x": 2, "y": 1, "z": 3}})
    assert ranks == pytest.approx({"x": 4 / 3, "y": 2.0, "z": 8 / 3})
    assert 0 < p < 1
    assert verdict(3, 3) == "reproduced" and verdict(0, 3) == "not reproduced" and verdict(1, 3) == "mixed"
    d = describe([1.0, 2.0, 3.0])
    assert d == {"max": 3.0, "min": 1.0, "mean": 2.0, "std": 1.0, "median": 2.0}




def test_progress_bar_on_a_terminal_only():
    import io

    from agrifly.experiments.runner import Progress

    out = io.StringIO()
    bar = Progress(20, "table5", stream=out, enabled=True)
    bar.advance(10)
    bar.advance(10)
    bar.close()
    text = out.getvalue()
    assert "\r" in text and "10/20 runs" in text and "20/20 runs" in text and "#" * 30 in text
    quiet = io.StringIO()
    Progress(20, "x", stream=quiet).advance(5)  # a StringIO is not a terminal: silent
    assert quiet.getvalue() == ""
