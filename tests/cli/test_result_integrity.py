"""Results that cannot lie: atomic result folders, the lock, interrupts, a full disk, one-line user errors.

The fault-injection tests run a small child process that writes through the same ResultFolder and run_guarded as
every dcsim command (no solver: fast), and send signals only to the pid they started."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from dcsim.cli.common import parse_list, parse_sets, run_guarded
from dcsim.core.component import ModelError
from dcsim.foundations.outputs import OutputError, ResultFolder, failed_path


def status_of(folder, name="summary.json"):
    return json.loads((folder / name).read_text())["status"]


def complete_result(target, text, extra=()):
    with ResultFolder(target, ["summary.json"]) as f:
        (f.path / "summary.json").write_text(json.dumps({"status": "writing", "run": text}))
        (f.path / "data.csv").write_text(text)
        for name in extra:
            (f.path / name).write_text(text)
        f.commit()


def test_commit_replaces_the_whole_folder_and_stamps_complete(tmp_path):
    target = tmp_path / "out"
    complete_result(target, "first", extra=["extra_from_first.png"])
    complete_result(target, "second")  # nothing of the first run is left
    assert sorted(p.name for p in target.iterdir()) == [".dcsim-files", "data.csv", "summary.json"]
    assert status_of(target) == "complete" and (target / "data.csv").read_text() == "second"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no lock, no temporary folder left


def test_a_folder_with_files_dcsim_did_not_write_is_refused_and_kept(tmp_path):
    """--out that holds a user's files (or the inputs: `--out models`) would lose them when the result replaces
    the folder: refused before any work, naming the folder and the file, every file left as it was."""
    user = tmp_path / "models"
    user.mkdir()
    (user / "my_machine.yaml").write_text("name: mine\n")
    with pytest.raises(OutputError, match=r"--out .*models holds 1 file\(s\) dcsim did not write there "
                                          r"\('my_machine.yaml'\)"):
        ResultFolder(user, ["summary.json"]).__enter__()
    assert (user / "my_machine.yaml").read_text() == "name: mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["models"]  # no lock, no temporary folder left

    target = tmp_path / "out"  # a user's note added to an earlier result: refused too
    complete_result(target, "first")
    (target / "notes.txt").write_text("keep me")
    with pytest.raises(OutputError, match=r"'notes.txt'"):
        complete_result(target, "second")
    assert (target / "notes.txt").read_text() == "keep me" and (target / "data.csv").read_text() == "first"

    failed = failed_path(tmp_path / "again")  # DIR.failed/ is replaced by a failure: the same rule
    failed.mkdir()
    (failed / "mine.csv").write_text("1,2")
    with pytest.raises(OutputError, match=r"again.failed holds 1 file\(s\) .*'mine.csv'"):
        ResultFolder(tmp_path / "again", ["summary.json"]).check()


def test_a_result_of_a_dcsim_before_the_manifest_is_still_replaced(tmp_path):
    target = tmp_path / "old"
    target.mkdir()
    (target / "summary.json").write_text(json.dumps({"status": "complete"}))
    (target / "timeseries.csv").write_text("t\n")
    complete_result(target, "new")
    assert (target / "data.csv").read_text() == "new" and not (target / "timeseries.csv").exists()


def test_a_folder_written_in_place_may_hold_other_files(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    ResultFolder(tmp_path, replaces=False).check()  # a resumable sweep adds its files, removes none


def test_a_failure_leaves_the_previous_result_and_goes_to_dir_failed(tmp_path):
    target = tmp_path / "out"
    complete_result(target, "good")
    with pytest.raises(RuntimeError):
        with ResultFolder(target, ["summary.json"]) as f:
            (f.path / "data.csv").write_text("half")
            raise RuntimeError("solver broke")
    assert (target / "data.csv").read_text() == "good" and status_of(target) == "complete"
    failed = failed_path(target)
    assert status_of(failed) == "failed"
    assert "solver broke" in json.loads((failed / "summary.json").read_text())["error"]
    complete_result(target, "good again")  # a complete run removes the stale failure beside it
    assert not failed.exists()


def test_a_part_that_finished_keeps_its_status(tmp_path):
    target = tmp_path / "cmp"
    with ResultFolder(target, ["comparison.json", "ls/summary.json", "dc/summary.json"]) as f:
        for kind, st in (("ls", "complete"), ("dc", "writing")):
            (f.path / kind).mkdir()
            (f.path / kind / "summary.json").write_text(json.dumps({"status": st}))
        f.finish("interrupted")
    failed = failed_path(target)
    assert not target.exists()
    assert status_of(failed, "comparison.json") == "interrupted"
    assert status_of(failed, "ls/summary.json") == "complete" and status_of(failed, "dc/summary.json") == "interrupted"


def test_second_writer_is_refused_and_a_dead_writers_leftovers_are_cleaned(tmp_path):
    target = tmp_path / "out"
    (tmp_path / ".out.tmp-999999").mkdir()  # a killed writer's temporary folder
    with ResultFolder(target) as first:
        assert not (tmp_path / ".out.tmp-999999").exists()
        with pytest.raises(OutputError, match=r"--out .*out: another dcsim \(pid \d+\) is writing"):
            ResultFolder(target).__enter__()
        first.commit()
    with ResultFolder(target) as again:  # the lock was released
        again.commit()


def test_unusable_out_is_refused_before_any_work(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(OutputError, match="exists and is a file"):
        ResultFolder(afile).check()
    with pytest.raises(OutputError, match="bytes; the file system allows"):
        ResultFolder(tmp_path / ("n" * 250)).check()
    with pytest.raises(OutputError, match="cannot create the folder"):
        ResultFolder(afile / "below" / "out").check()


CHILD = textwrap.dedent("""
    import json, resource, sys, time
    from dcsim.cli.common import run_guarded, result_folder
    from dcsim.foundations import interrupts
    mode, target = sys.argv[1], sys.argv[2]
    if mode == "disk":
        resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))  # a full disk after 20 kB
    def command(args):
        with result_folder(target, "summary.json") as folder:
            (folder.path / "summary.json").write_text(json.dumps({"status": "writing"}))
            print("writing", flush=True)
            try:
                with open(folder.path / "timeseries.csv", "w") as f:
                    for i in range(10 ** 6):
                        f.write("%d,%r\\n" % (i, i * 0.5))
                        f.flush()
                        if mode != "disk":
                            time.sleep(0.001)
            except interrupts.Interrupted as exc:  # as `dcsim run` does: the time the result had reached
                exc.t = i * 0.01
                raise
            folder.commit()
        return 0
    sys.exit(run_guarded(command, None))
""")


def start_child(tmp_path, mode, target):
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    proc = subprocess.Popen([sys.executable, str(script), mode, str(target)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    return proc


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_while_writing_keeps_the_earlier_result_and_marks_the_new(tmp_path, sig, code):
    target = tmp_path / "out"
    complete_result(target, "earlier")
    proc = start_child(tmp_path, "signal", target)
    try:
        assert proc.stdout.readline().strip() == "writing"
        time.sleep(0.3)
        os.kill(proc.pid, sig)  # only the process this test started
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == code
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("interrupted at t = ") and signal.Signals(sig).name in lines[0]
    assert (target / "data.csv").read_text() == "earlier" and status_of(target) == "complete"
    assert status_of(failed_path(target)) == "interrupted"
    assert not list(tmp_path.glob(".out.tmp-*")) and not (tmp_path / "out.lock").exists()


def test_full_disk_keeps_the_earlier_result_and_says_so_in_one_line(tmp_path):
    target = tmp_path / "out"
    complete_result(target, "earlier")
    proc = start_child(tmp_path, "disk", target)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 5, err
    assert len(err.strip().splitlines()) == 1 and "File too large" in err and "Traceback" not in err
    assert (target / "data.csv").read_text() == "earlier"
    assert status_of(failed_path(target)) == "failed"


def test_user_errors_are_one_line_and_internal_errors_hint_at_debug(capsys):
    def bad_user(args):
        raise ModelError("m.yaml: components.cyl: bad")

    def bug(args):
        raise KeyError("oops")

    assert run_guarded(bad_user, None) == 2
    assert capsys.readouterr().err == "error: m.yaml: components.cyl: bad\n"
    assert run_guarded(bug, None) == 1
    err = capsys.readouterr().err
    assert "--debug" in err and "Traceback" not in err
    run_guarded(bug, None, debug=True)
    assert "Traceback" in capsys.readouterr().err


def test_option_values_are_checked_with_the_option_named():
    with pytest.raises(ModelError, match=r"--set pump.V_max=\{: the value is not valid YAML"):
        parse_sets(["pump.V_max={"])
    with pytest.raises(ModelError, match="expected one value"):
        parse_sets(["pump.V_max=[1, 2]"])
    with pytest.raises(ValueError, match="--orders 1,x: expected comma-separated int"):
        parse_list("1,x", "--orders", int, count=3)
    with pytest.raises(ValueError, match="expected 3 comma-separated values, got 2"):
        parse_list("1,2", "--orders", int, count=3)
