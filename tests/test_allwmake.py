"""./Allwmake's Debian step (etc/aptFunctions): only missing packages are
installed, and apt-get waits for another apt's lock, with a timeout and a
message that names the lock, instead of stopping at "Could not get lock".

The functions run against a fake apt-get and dpkg-query on PATH, so these
tests need neither root nor the network.
"""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOCKED = "E: Could not get lock /var/lib/apt/lists/lock. It is held by process 4242 (apt-get)"


def _fakes(tmp_path: Path, locked_calls: int) -> Path:
    """A bin folder whose apt-get fails on its lock ``locked_calls`` times, then works."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "apt-get").write_text(f"""#!/bin/bash
count=$(cat "{tmp_path}/calls" 2>/dev/null || echo 0)
echo $((count + 1)) > "{tmp_path}/calls"
echo "$*" >> "{tmp_path}/arguments"
if [ "$count" -lt {locked_calls} ]; then echo "{LOCKED}" 1>&2; exit 100; fi
echo "done: $*"
""")
    (bin_dir / "dpkg-query").write_text("""#!/bin/bash
case "${!#}" in
    openfoam|make) printf 'install ok installed' ;;
    *) echo "dpkg-query: no packages found matching ${!#}" 1>&2; exit 1 ;;
esac
""")
    for f in bin_dir.iterdir():
        f.chmod(0o755)
    return bin_dir


def _bash(tmp_path: Path, script: str, locked_calls: int = 0,
          **env: str) -> subprocess.CompletedProcess[str]:
    path = f"{_fakes(tmp_path, locked_calls)}:/usr/bin:/bin"
    return subprocess.run(["bash", "-c", f'. "{ROOT}/etc/aptFunctions" && {script}'],
                          capture_output=True, text=True, timeout=60,
                          env={"PATH": path, "VB_APT_LOCK_POLL": "0.2"} | env)


def test_only_the_packages_that_are_not_installed_are_named(tmp_path: Path) -> None:
    result = _bash(tmp_path, "missingPackages openfoam slurm-wlm make munge")
    assert result.stdout.split() == ["slurm-wlm", "munge"]


def test_apt_get_waits_for_the_lock_and_then_runs(tmp_path: Path) -> None:
    start = time.monotonic()
    result = _bash(tmp_path, f'aptGet "{tmp_path}/log" update', locked_calls=3)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "calls").read_text().strip() == "4"
    assert time.monotonic() - start >= 3 * 0.2
    assert "waiting for apt's lock (Could not get lock /var/lib/apt/lists/lock" in result.stderr
    assert result.stderr.count("waiting") == 1
    # apt's own wait for dpkg's lock is asked for too
    assert "-o DPkg::Lock::Timeout=0.2 update" in (tmp_path / "arguments").read_text()


def test_a_lock_held_past_the_timeout_is_a_clear_failure(tmp_path: Path) -> None:
    result = _bash(tmp_path, f'aptGet "{tmp_path}/log" install -y munge', locked_calls=1000,
                   VB_APT_LOCK_TIMEOUT="1")
    assert result.returncode == 2
    last = result.stderr.strip().splitlines()[-1]
    assert "still holds its lock after 1 s" in last
    assert "held by process 4242 (apt-get)" in last and "VB_APT_LOCK_TIMEOUT" in last


def test_another_failure_is_not_waited_for(tmp_path: Path) -> None:
    bin_dir = _fakes(tmp_path, 0)
    (bin_dir / "apt-get").write_text("#!/bin/bash\necho 'E: Unable to locate package nope' 1>&2\nexit 100\n")
    result = subprocess.run(["bash", "-c", f'. "{ROOT}/etc/aptFunctions" && aptGet "{tmp_path}/log" '
                             "install nope"], capture_output=True, text=True, timeout=30,
                            env={"PATH": f"{bin_dir}:/usr/bin:/bin"})
    assert result.returncode == 1
    assert f"failed, see {tmp_path}/log" in result.stderr
    assert "Unable to locate package nope" in (tmp_path / "log").read_text()
