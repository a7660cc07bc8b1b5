"""``run --out``: only an empty folder or an earlier run's is replaced, nothing next to it is
touched, and every output path that cannot be written gives one line naming it (exit 2 before the
run, 1 during it) with nothing left behind."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.results.writer import MARKER

ROOT = Path(__file__).resolve().parents[1]
MERGE = ROOT / "configs" / "merge.yaml"


def sumo_cfs(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sumo_cfs", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


def run_merge(out: str, cwd: Path, *extra: str) -> subprocess.CompletedProcess:
    return sumo_cfs("run", str(MERGE), "--out", out, "--steps", "3", "--quiet", *extra, cwd=cwd)


def tree(folder: Path) -> dict[str, bytes]:
    return {str(f.relative_to(folder)): f.read_bytes() if f.is_file() else b"<dir>"
            for f in sorted(folder.rglob("*"))}


def in_process(*args: str) -> subprocess.CompletedProcess:
    """``sumo_cfs ARGS`` through click's runner (no interpreter start-up), as a completed process;
    an exception the command did not turn into an exit status counts as a traceback."""
    result = CliRunner().invoke(main, list(args))
    stderr = result.stderr
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        stderr += f"Traceback: {result.exception!r}"
    return subprocess.CompletedProcess(args, result.exit_code, result.stdout, stderr)


def one_line(proc: subprocess.CompletedProcess, status: int, *names: str) -> str:
    assert proc.returncode == status, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert all(n in lines[0] for n in names), lines[0]
    return lines[0]


def test_a_users_folder_and_its_siblings_are_never_replaced(tmp_path):
    """The reported case: p2 with files, and a sibling p2.old."""
    (tmp_path / "p2" / "sub").mkdir(parents=True)
    (tmp_path / "p2" / "sub" / "a.txt").write_text("a")
    (tmp_path / "p2" / "b.txt").write_text("b")
    (tmp_path / "p2.old").mkdir()
    (tmp_path / "p2.old" / "c.txt").write_text("c")
    before = tree(tmp_path)
    one_line(run_merge("p2", tmp_path), 2, "p2", "not empty", MARKER)
    assert tree(tmp_path) == before


def test_an_earlier_run_or_an_empty_folder_is_replaced_and_nothing_else_changes(tmp_path):
    (tmp_path / "r").mkdir()
    (tmp_path / "r.old").mkdir()
    (tmp_path / "r.old" / "keep.txt").write_text("keep")
    assert run_merge("r", tmp_path).returncode == 0  # an empty folder
    assert (tmp_path / "r" / MARKER).is_file() and (tmp_path / "r" / "summary.csv").is_file()
    (tmp_path / "r" / "summary.csv").write_text("stale")
    assert run_merge("r", tmp_path).returncode == 0  # an earlier run: replaced
    assert (tmp_path / "r" / "summary.csv").read_text() != "stale"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r", "r.old"]
    assert (tmp_path / "r.old" / "keep.txt").read_text() == "keep"


def test_a_users_folder_named_like_the_partial_one_is_not_removed(tmp_path):
    (tmp_path / "r.partial").mkdir()
    (tmp_path / "r.partial" / "mine.txt").write_text("mine")
    one_line(run_merge("r", tmp_path), 2, "r.partial")
    assert (tmp_path / "r.partial" / "mine.txt").read_text() == "mine"
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("out, names", [
    (".", ["--out ."]), ("", ["--out"]), ("/", ["--out /"]), ("..", ["--out .."]),
    ("file.txt", ["file.txt", "is not a folder"]),
    ("file.txt/sub", ["file.txt/sub", "Not a directory"]),
    ("x" * 256, ["x" * 256, "longer than 255"]),
    ("deep/" + "y" * 256 + "/r", ["longer than 255"]),
    ("link", ["link", "symbolic link"]),
])
def test_an_output_path_that_cannot_be_used_gives_one_line_before_the_run(tmp_path, monkeypatch,
                                                                         out, names):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file.txt").write_text("mine")
    (tmp_path / "target").mkdir()
    (tmp_path / "link").symlink_to("target")
    before = tree(tmp_path)
    one_line(in_process("run", str(MERGE), "--out", out, "--steps", "3", "--quiet"), 2, *names)
    assert tree(tmp_path) == before


def test_a_name_that_leads_out_of_results_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "victim").mkdir()
    (tmp_path / "victim" / "keep.txt").write_text("keep")
    cfg = tmp_path / "bad.yaml"
    for name in ("../victim", "/tmp/victim", "a/b", ".."):
        cfg.write_text(f"name: '{name}'\nvehicles:\n  - {{id: a, x: 0, y: 0}}\n")
        for command in ("validate", "run"):
            one_line(in_process(command, str(cfg)), 2, "bad.yaml", "name:")
    assert (tmp_path / "victim" / "keep.txt").read_text() == "keep"
    assert not (tmp_path / "results").exists()


def _private_mount() -> bool:
    """A user and mount namespace where a tmpfs can be mounted (no root needed, nothing global)."""
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs tmpfs /mnt"],
                           capture_output=True)
    return probe.returncode == 0


needs_mount = pytest.mark.skipif(not _private_mount(), reason="no private mount namespace")


def in_mount(tmp_path: Path, options: str, *args: str) -> tuple[subprocess.CompletedProcess, str]:
    """``sumo_cfs ARGS`` with ``tmp_path/mnt`` a tmpfs mounted with ``options`` for that process
    only; returns its result and what was left on the tmpfs (gone with the namespace)."""
    (tmp_path / "mnt").mkdir()
    command = " ".join(f"'{a}'" for a in (sys.executable, "-m", "sumo_cfs", *args))
    script = (f"mount -t tmpfs -o {options} tmpfs mnt && {command}; s=$?; "
              "echo left: $(ls -A mnt) > left.txt; exit $s")
    proc = subprocess.run(["unshare", "-rm", "sh", "-c", script], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    return proc, (tmp_path / "left.txt").read_text().strip()


@needs_mount
def test_a_full_disk_during_the_run_gives_one_line_and_leaves_nothing(tmp_path):
    proc, left = in_mount(tmp_path, "size=300k", "run", str(MERGE), "--out", "mnt/r", "--quiet",
                          "--set", "sim.duration=20")
    one_line(proc, 1, "mnt/r.partial/", "No space left on device", "nothing written to mnt/r")
    assert left == "left:"


@needs_mount
def test_a_read_only_location_gives_one_line_before_the_run(tmp_path):
    proc, left = in_mount(tmp_path, "ro", "run", str(MERGE), "--out", "mnt/r", "--quiet")
    one_line(proc, 2, "mnt/r", "Read-only file system")
    assert left == "left:"
