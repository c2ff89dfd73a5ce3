"""The reproduction harness: quick end to end, resume, repair, executors, statistics."""



from agrifly.cli import main


def test_reproduce_cli_and_bad_input(tmp_path, capsys):
    assert main(["reproduce", "--quick", "--only", "terrain", "--out", str(tmp_path / "r")]) == 0
    assert "report.md" in capsys.readouterr().out
    for args, fragment in ((["--only", "table9"], "unknown experiment 'table9'"), (["--runs", "1"], "runs must be >= 2"),
                           (["--jobs", "0"], "jobs must be >= 1")):
        assert main(["reproduce", "--quick", *args, "--out", str(tmp_path / "bad")]) == 2
        assert fragment in capsys.readouterr().err


def test_a_dask_scheduler_not_reached_is_one_line_and_leaves_no_store(tmp_path, capsys):
    """A bad address had ended in an internal error (ValueError), leaving the output directory with its run store."""
    out = tmp_path / "rp"
    assert main(["reproduce", "--quick", "--only", "table8", "--executor", "dask", "--scheduler", "notanaddress",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("agrifly: error: cannot reach the Dask scheduler 'notanaddress': ")
    assert not out.exists()
