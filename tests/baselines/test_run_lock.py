"""One trainer per run folder (baselines/run_lock.py): a second sweep or an orphaned worker skips a locked run."""

import subprocess
import sys
from pathlib import Path

import pytest

from baselines.run_lock import RunLockedError, run_lock
from baselines.train import RunPaths, RunSpec, run

CONFIGS = Path(__file__).parent / "configs"
HOLD_LOCK = """
import sys, time
from pathlib import Path
from baselines.run_lock import run_lock
with run_lock(Path(sys.argv[1])):
    print("locked", flush=True)
    time.sleep(60)
"""


def test_a_held_lock_refuses_a_second_holder_and_is_free_again_after(tmp_path):
    message = r"another process is training this run \(it holds .lock\)"
    with run_lock(tmp_path / "run"), pytest.raises(RunLockedError, match=message), run_lock(tmp_path / "run"):
        pass
    with run_lock(tmp_path / "run"):
        pass


def test_a_run_locked_by_another_process_is_skipped_untouched_and_free_once_it_dies(tmp_path):
    spec = RunSpec("et-sac", "Pendulum-v1", 0, out=tmp_path, episodes=1, config_dir=CONFIGS)
    repo = Path(__file__).resolve().parents[2]
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD_LOCK, str(spec.run_dir)], cwd=repo, stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert run(spec) == "skipped (another process is training it)"
        assert sorted(p.name for p in spec.run_dir.iterdir()) == [".lock"]
    finally:
        holder.kill()  # a killed holder leaves no stale lock: the kernel releases flock locks
        holder.wait()
        holder.stdout.close()
    assert run(spec) == "trained"
    assert RunPaths(spec.run_dir).agent.is_file()
