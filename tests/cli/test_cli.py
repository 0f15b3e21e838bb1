"""The command line: ``posekit demo`` runs every section and prints the right numbers."""

import re
import subprocess
import sys

import numpy as np

from posekit.cli import main
from posekit.cli.demo import SECTIONS


def test_demo_prints_every_section(capsys):
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    for name in SECTIONS:
        assert f"== {name} ==" in out


def test_demo_gimbal_lock_errors_at_the_floor(capsys):
    main(["demo", "--section", "gimbal-lock"])
    rows = [line for line in capsys.readouterr().out.splitlines() if "e-" in line and "[" in line]
    ours = [float(line.split("]")[1].split()[0]) for line in rows]
    assert len(ours) == 4 and max(ours) <= 2e-15


def test_demo_meca500_matches_the_closed_form(capsys):
    main(["demo", "--section", "meca500"])
    out = capsys.readouterr().out
    numbers = [float(x) for x in re.findall(r"-?\d+\.\d*", out.split("angles")[1].split("deg")[0])]
    want = np.degrees([-np.arctan(1 / np.sqrt(2)), np.pi / 6, np.arctan(np.sqrt(2))])
    assert np.abs(np.array(numbers) - want).max() <= 1e-4


def test_unknown_section_is_rejected(capsys):
    assert main(["demo", "--section", "nope"]) == 1
    assert "posekit demo: error: argument SECTION: invalid choice: 'nope'" in capsys.readouterr().err
    assert main(["demo", "su2", "nope"]) == 1


def test_console_entry_point_runs():
    out = subprocess.run([sys.executable, "-m", "posekit.cli", "demo", "--section", "su2"],
                         capture_output=True, text=True, check=True).stdout
    rows = [line for line in out.splitlines() if line.strip().startswith(("Mobius", "w(R n)"))]
    lhs, rhs = (complex(line.split("=")[1].strip()) for line in rows)
    assert abs(lhs - rhs) <= 1e-12


def test_demo_registration_robust_fit_close_to_inlier_fit(capsys):
    main(["demo", "--section", "registration"])
    row = capsys.readouterr().out.splitlines()[2]
    least, tukey, inliers = (float(v) for v in re.findall(r"(?:squares|IRLS|only) (\d+\.\d+)", row))
    assert tukey <= 2 * inliers < least


def test_demo_progress_bar_on_a_terminal_leaves_the_text_unchanged(capsys, monkeypatch):
    main(["demo", "su2", "half-turns"])
    plain = capsys.readouterr().out
    monkeypatch.setattr("sys.stderr.isatty", lambda: True)
    main(["demo", "su2", "half-turns"])
    captured = capsys.readouterr()
    assert captured.out == plain and "== su2 ==" in plain and "== half-turns ==" in plain
