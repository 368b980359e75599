"""The output folders through the real command line (`railride.cli.main`): a bad `--out`
or `--plot` is refused (exit code 2, one line on stderr, no traceback, nothing written),
and `--out` never deletes what railride did not write."""

import pytest

from helpers.bad_inputs import assert_refused, railride, tree
from helpers.recordings import recording
from helpers.studies import SCENARIO, STUDY

GOOD_CSV = recording(20.0)

# name: (files {name: text or bytes}, arguments, words the one line must hold), as in
# test_bad_inputs.py; a fourth item is the folder to run in (default: {d}).
CASES = {
    "run: --out is a regular file": (
        {"s.toml": SCENARIO, "f.txt": "mine"},
        ["run", "{d}/s.toml", "--out", "{d}/f.txt"],
        ["f.txt", "--out", "is a file"],
    ),
    "run: --out holds the scenario": (
        {"x/s.toml": SCENARIO, "x/mine.txt": "mine"},
        ["run", "{d}/x/s.toml", "--out", "{d}/x"],
        ["--out", "holds the input"],
    ),
    "run: --out above the scenario": (
        {"x/s.toml": SCENARIO},
        ["run", "{d}/x/s.toml", "--out", "{d}"],
        ["--out", "holds the input"],
    ),
    "run: --out .": (
        {"x/s.toml": SCENARIO, "w/mine.txt": "mine"},
        ["run", "{d}/x/s.toml", "--out", "."],
        ["--out", "current folder"],
        "w",
    ),
    "run: --out under /proc": (
        {"s.toml": SCENARIO},
        ["run", "{d}/s.toml", "--out", "/proc/railride"],
        ["/proc/railride", "--out", "cannot write"],
    ),
    "study: --out holds files": (
        {"s.toml": SCENARIO, "st.toml": STUDY, "o/mine.txt": "mine"},
        ["study", "{d}/st.toml", "--out", "{d}/o"],
        ["--out", "did not write", "--force"],
    ),
    "track: --plot at an existing file": (
        {"f.png": "mine"},
        ["track", "jungang", "--plot", "{d}/f.png"],
        ["f.png", "--plot", "is a file"],
    ),
    "comfort: --plot at an existing file": (
        {"r.csv": GOOD_CSV, "f.png": "mine"},
        ["comfort", "{d}/r.csv", "--plot", "{d}/f.png"],
        ["f.png", "--plot", "is a file"],
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_bad_output_place_is_one_line_naming_it(tmp_path, capsys, monkeypatch, name):
    assert_refused(CASES[name], tmp_path, capsys, monkeypatch)


def test_out_on_a_folder_of_user_files_is_refused_and_kept(tmp_path, capsys, monkeypatch):
    """The data-loss case: a folder of the user's is never replaced without --force."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SCENARIO)
    mine = tmp_path / "results"
    (mine / "sub").mkdir(parents=True)
    (mine / "notes.txt").write_text("my notes")
    (mine / "sub" / "data.csv").write_text("1,2,3\n")
    code, _, err = railride(capsys, "run", tmp_path / "s.toml", "--out", mine, "--quiet")
    assert code == 2 and "--force" in err and "results" in err
    assert (mine / "notes.txt").read_text() == "my notes"
    assert (mine / "sub" / "data.csv").read_text() == "1,2,3\n"
    assert tree(mine) == {"notes.txt", "sub", "sub/data.csv"}


@pytest.mark.slow
def test_railride_output_is_replaced_and_force_replaces_a_user_folder(
    tmp_path, capsys, monkeypatch
):
    """A folder railride wrote (marker inside) is replaced by the next run; --force
    replaces any other; the marker is written each time."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(SCENARIO)
    out = tmp_path / "out"
    assert railride(capsys, "run", tmp_path / "s.toml", "--out", out, "--quiet")[0] == 0
    assert (out / ".railride-output").is_file() and (out / "summary.json").is_file()
    (out / "stale.txt").write_text("from before")
    assert railride(capsys, "run", tmp_path / "s.toml", "--out", out, "--quiet")[0] == 0
    assert not (out / "stale.txt").exists() and (out / "summary.json").is_file()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("x")
    code, _, err = railride(capsys, "run", tmp_path / "s.toml", "--out", mine, "--quiet", "--force")
    assert code == 0, err
    assert not (mine / "notes.txt").exists() and (mine / ".railride-output").is_file()


def test_force_never_writes_over_the_inputs_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "x"
    folder.mkdir()
    (folder / "s.toml").write_text(SCENARIO)
    code, _, err = railride(capsys, "run", folder / "s.toml", "--out", folder, "--force")
    assert code == 2 and "holds the input" in err
    assert (folder / "s.toml").read_text() == SCENARIO


def test_plot_folders_are_marked_and_refuse_user_folders(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.csv").write_text(GOOD_CSV)
    plots = tmp_path / "plots"
    code, _, err = railride(capsys, "comfort", tmp_path / "r.csv", "--plot", plots)
    assert code == 0, err
    assert tree(plots) == {
        ".railride-output",
        "spectra.png",
        "continuous_comfort.png",
        "weightings.png",
    }
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "photo.png").write_bytes(b"png")
    code, _, err = railride(capsys, "track", "jungang", "--plot", mine)
    assert code == 2 and "--plot" in err and (mine / "photo.png").read_bytes() == b"png"
