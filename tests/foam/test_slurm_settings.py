"""The Slurm executor's parts that need no cluster: Slurm's listings, site files, the job script."""

from __future__ import annotations

import os
import subprocess
from datetime import datetime
from pathlib import Path

import pytest

from pyanalysis.errors import ParameterError
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.foam.slurm import (
    STATUS_FILE,
    SlurmSettings,
    job_script,
    parse_sacct,
    parse_squeue,
    site_settings,
)


def test_squeue_wait_statuses_become_exit_statuses() -> None:
    # squeue -O exit_code prints the wait status: code << 8, or the signal
    text = ("5|FAILED|768|2026-12-15T07:01:27|2026-12-15T07:01:29|/runs/a|\n"
            "6|CANCELLED|15|2026-12-15T07:01:27|2026-12-15T07:01:28|/runs/b|\n"
            "7|PENDING|0|N/A|N/A|/runs/c d|\n"
            "garbage line\n")
    jobs = parse_squeue(text)
    assert sorted(jobs) == ["5", "6", "7"]
    assert (jobs["5"].state, jobs["5"].exit_code) == ("FAILED", 3)
    assert (jobs["6"].state, jobs["6"].exit_code) == ("CANCELLED", 128 + 15)
    start = datetime(2026, 12, 15, 7, 1, 27).timestamp()
    assert jobs["5"].span == (start, start + 2)
    assert jobs["7"].span is None and jobs["7"].workdir == "/runs/c d"


def test_sacct_states_and_exit_codes() -> None:
    text = ("12|CANCELLED by 1000|0:15|2026-12-15T07:00:00|2026-12-15T07:00:10|/runs/a\n"
            "13|COMPLETED|0:0|2026-12-15T07:00:00|2026-12-15T07:01:00|/runs/b\n"
            "14|OUT_OF_MEMORY|0:125|Unknown|Unknown|/runs/c\n")
    jobs = parse_sacct(text)
    assert (jobs["12"].state, jobs["12"].exit_code) == ("CANCELLED", 143)
    assert (jobs["13"].state, jobs["13"].exit_code) == ("COMPLETED", 0)
    assert jobs["13"].end - jobs["13"].start == 60
    assert jobs["14"].state == "OUT_OF_MEMORY" and jobs["14"].span is None


def test_site_file_with_the_command_line_on_top(tmp_path: Path) -> None:
    site = tmp_path / "slurm.toml"
    site.write_text('partition = "compute"\ntime = "1:00:00"\nmpi_launcher = "srun"\n'
                    'sbatch_args = ["--account=granular"]\npoll = 5\n')
    settings = site_settings(site, time="2:00:00", sbatch_args=["--mem-per-cpu=2G"])
    assert settings.sbatch_options() == ["--partition=compute", "--time=2:00:00",
                                         "--account=granular", "--mem-per-cpu=2G"]
    assert (settings.mpi_launcher, settings.poll) == ("srun", 5)
    assert site_settings(site, partition="debug").partition == "debug"


@pytest.mark.parametrize(("text", "named"), [
    ('partitoin = "x"\n', "partitoin"),
    ('sbatch_args = "--account=x"\n', "a list of strings"),
    ('sbatch_args = ["--ntasks=4"]\n', "--np sets it"),
    ('sbatch_args = ["-n4"]\n', "--np sets it"),
    ('sbatch_args = ["--time=10"]\n', "time sets it"),
    ('sbatch_args = ["--requeue"]\n', "resumes the case"),
    ('mpi_launcher = "mpiexec"\n', "mpi_launcher"),
    ('poll = 0\n', "poll"),
    ('partition = "a b"\n', "one word"),
    ('partition = \n', "a TOML file"),
])
def test_bad_site_files_are_refused_with_the_setting_named(tmp_path: Path, text: str,
                                                           named: str) -> None:
    site = tmp_path / "slurm.toml"
    site.write_text(text)
    with pytest.raises(ParameterError) as error:
        site_settings(site)
    assert named in str(error.value)


def _run_job_script(tmp_path: Path, settings: SlurmSettings, allrun: str) -> tuple[int, str]:
    """Run the job script of a case whose Allrun is ``allrun``, as slurmd would (bash, in the case)."""
    case = tmp_path / "campaign" / "case"
    case.mkdir(parents=True)
    (case / "Allrun").write_text("#!/bin/bash\n" + allrun)
    (case / "Allrun").chmod(0o755)
    script = job_script(case, ["./Allrun", "-np", "2"], case / ".allrun.stderr", 2, settings)
    env = {"PATH": os.environ["PATH"], "SLURM_JOB_ID": "42"}
    result = subprocess.run(["bash", "-c", script], cwd=case, env=env, capture_output=True,
                            text=True)
    return result.returncode, result.stdout


def test_the_job_script_records_allruns_status_in_the_project_environment(tmp_path: Path) -> None:
    code, out = _run_job_script(tmp_path, SlurmSettings(),
                                'echo "$VB_PROJECT_DIR|$*|${VB_MPI_LAUNCHER-none}"; exit 3\n')
    assert code == 3
    assert out.strip() == f"{PROJECT_DIR}|-np 2|none"
    job, status, start, end = (tmp_path / "campaign" / "case" / STATUS_FILE).read_text().split()
    assert (job, status) == ("42", "3") and 0 <= float(end) - float(start) < 10


def test_the_job_script_hands_allrun_the_sites_launcher(tmp_path: Path) -> None:
    settings = SlurmSettings(mpi_launcher="srun", srun_args=("--mpi=pmix",))
    code, out = _run_job_script(tmp_path, settings, 'echo "$VB_MPI_LAUNCHER"\n')
    assert code == 0 and out.strip() == "srun --mpi=pmix"


def test_the_job_script_asks_for_the_cases_tasks_and_lets_the_site_decide_the_rest() -> None:
    case = Path("/runs/sweep/Gamma1.2")
    settings = SlurmSettings(partition="compute", sbatch_args=("--exclusive",))
    lines = job_script(case, ["./Allrun"], case / "err", 4, settings).splitlines()
    options = [line.removeprefix("#SBATCH ") for line in lines if line.startswith("#SBATCH")]
    assert options[:4] == ["--job-name=sweep/Gamma1.2", f"--chdir={case}", "--output=/dev/null",
                           f"--error={case / 'err'}"]
    assert options[4:] == ["--ntasks=4", "--no-requeue", "--partition=compute", "--exclusive"]


@pytest.mark.parametrize(("given", "named"), [
    # Before: the newline added "#SBATCH --requeue", the option the checks forbid
    ({"sbatch_args": ["--account=x\n#SBATCH --requeue"]}, "sbatch_args"),
    ({"sbatch_args": ["--comment=a\rb"]}, "sbatch_args"),
    ({"partition": "debug\x1b"}, "partition"),
    ({"time": "1:00\x00"}, "time"),
])
def test_control_characters_are_refused(given: dict[str, object], named: str) -> None:
    with pytest.raises(ParameterError, match="without control characters") as error:
        site_settings(None, **given)  # type: ignore[arg-type]
    assert named in str(error.value)


def test_a_slurm_without_its_configuration_is_not_an_option_out_of_range(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Before: 'sbatch options = ... is out of range' for a machine whose Slurm has no slurm.conf."""
    from pyanalysis.errors import ExecutionFailed
    from pyanalysis.foam import slurm

    refusal = ('sbatch: error: s_p_parse_file: unable to read "/etc/slurm/slurm.conf": '
               "No such file or directory")
    monkeypatch.setattr(slurm.shutil, "which", lambda command: f"/usr/bin/{command}")
    monkeypatch.setattr(slurm, "_run", lambda argv, stdin=None: subprocess.CompletedProcess(
        argv, 1, "", refusal))
    with pytest.raises(ExecutionFailed) as error:
        slurm.SlurmExecutor(SlurmSettings()).check(1)
    assert "out of range" not in str(error.value) and "slurm.conf" in str(error.value)
    # An option that sbatch refuses is still the option's fault
    monkeypatch.setattr(slurm, "_run", lambda argv, stdin=None: subprocess.CompletedProcess(
        argv, 1, "", "sbatch: error: Requested node configuration is not available"))
    with pytest.raises(ParameterError, match="sbatch options"):
        slurm.SlurmExecutor(SlurmSettings()).check(1)
