"""Pool workers die with their parent: `kill -9` of a run leaves no worker behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")

WORKER_MODULE = '''
import os, time
from pathlib import Path

def init(folder):
    Path(folder, f"worker-{os.getpid()}").touch()

def slow(x):
    time.sleep(float(x[0]))
    return 0.0
'''

PARENT = '''
import sys, threading, time
import numpy as np
from jsbcub.ga.evaluators import ProcessPoolEvaluator
import sleeper

def run():
    ev = ProcessPoolEvaluator(sleeper.slow, 2, initializer=sleeper.init,
                              initargs=(sys.argv[1],))
    ev(np.full((4, 1), 120.0))

if sys.argv[2] == "thread":      # made in a worker thread: the watchdog alone
    t = threading.Thread(target=run)
    t.start()
    t.join()
else:
    run()
'''


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:                                  # a zombie is dead for our purpose
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return True


@pytest.mark.parametrize("where", ["main", "thread"])
def test_kill_9_of_the_parent_ends_its_pool_workers(tmp_path, where):
    (tmp_path / "sleeper.py").write_text(textwrap.dedent(WORKER_MODULE))
    marks = tmp_path / "marks"
    marks.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])]))
    parent = subprocess.Popen([sys.executable, "-c", PARENT, str(marks), where], env=env,
                              start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while len(list(marks.iterdir())) < 2 and time.monotonic() < deadline:
            assert parent.poll() is None, "the parent ended before its workers started"
            time.sleep(0.1)
        pids = [int(p.name.split("-")[1]) for p in marks.iterdir()]
        assert len(pids) == 2 and all(_alive(p) for p in pids)
        parent.send_signal(signal.SIGKILL)
        parent.wait(10)
        deadline = time.monotonic() + 10
        while any(_alive(p) for p in pids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(p) for p in pids), f"workers {pids} outlived their parent"
    finally:
        if parent.poll() is None:
            parent.kill()
        for p in marks.iterdir():
            pid = int(p.name.split("-")[1])
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
