"""``posekit demo --section contours``: the coupled fit recovers the pose, the uncoupled one loses
the hidden contour, and ``--plot DIR`` saves the figure."""

import re

from posekit.cli import main


def test_contour_section_numbers(capsys):
    assert main(["demo", "--section", "contours"]) == 0
    out = capsys.readouterr().out
    coupled = re.search(r"coupled\s+rotation error (\d+\.\d+) deg, translation (\d+\.\d+) %", out)
    assert coupled and float(coupled.group(1)) < 0.1 and float(coupled.group(2)) < 0.5
    assert "iterations, converged" in out
    hidden = re.search(r"\(hidden\) (\d+\.\d+|lost)", out)
    assert hidden and (hidden.group(1) == "lost" or float(hidden.group(1)) > 2.0)
    assert "figure" not in out


def test_plot_option_saves_the_figure(tmp_path, capsys):
    assert main(["demo", "--section", "contours", "--plot", str(tmp_path / "figs")]) == 0
    out = capsys.readouterr().out
    path = tmp_path / "figs" / "contours.png"
    assert f"figure: {path}" in out
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Another section in the same directory adds its own figure and keeps this one.
    assert main(["demo", "--section", "su2", "--plot", str(tmp_path / "figs")]) == 0
    assert "Mobius" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == ["contours.png", "su2.png"]
