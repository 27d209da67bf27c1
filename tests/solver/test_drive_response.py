"""The paper's Fig. 2a: below onset the bed answers at the drive frequency."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pyanalysis.analysis.flow import dominant_tone
from pyanalysis.foam import make_case, read_probes, run_case


def test_bouncing_probe_oscillates_at_the_drive_frequency(tmp_path: Path) -> None:
    periods, spin_up = 12, 4
    case = make_case(tmp_path / "bouncing", Gamma=0.9, nx=32, nz=32, periods=periods,
                     averageFrom=spin_up, writeEvery=periods)
    run_case(case)
    probes = read_probes(case, "U")
    centre = int(np.argmin(np.hypot(probes.locations[:, 0] - 5, probes.locations[:, 2] - 5)))
    tone = dominant_tone(probes.time, probes.values[:, centre, 2],
                         t_start=2 * math.pi * spin_up)
    assert abs(tone.omega - 1.0) < 0.01
    assert tone.amplitude > 0.5  # a strong response, not noise
