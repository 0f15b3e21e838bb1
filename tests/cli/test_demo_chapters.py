"""The demo sections of chapter 3 and of rigid motion print what the closed forms give."""

import re

import numpy as np

from posekit.cli import main


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?\d+\.\d*(?:e[-+]\d+)?", text)]


def test_quaternion_section_matches_hamiltons_rules(capsys):
    main(["demo", "quaternions"])
    out = capsys.readouterr().out
    assert "i j = k, j i = -k, i^2 = -1, i j k = -1" in out
    norm_line = next(line for line in out.splitlines() if "norm |q|" in line)
    assert abs(_numbers(norm_line)[0] - np.sqrt(30.0)) <= 1e-12
    for label, want in (("inverse q^-1 q", [1, 0, 0, 0]), ("exp(log q)", [1, 2, 3, 4]),
                        ("(q^0.5)^2", [1, 2, 3, 4])):
        line = next(line for line in out.splitlines() if label in line)
        assert np.allclose(_numbers(line.split(label)[1]), want, atol=1e-6)
    rotated = out.split("u v u* =")[1].splitlines()[0]
    assert np.allclose(_numbers(rotated), [0, 0, 1, 0], atol=1e-6)  # a quarter turn about z takes i to j
    assert abs(_numbers(out.split("Angular displacement")[1])[-1] - 30.0) <= 1e-8


def test_rigid_motion_section_matches_the_screw(capsys):
    main(["demo", "rigid-motion"])
    lines = capsys.readouterr().out.splitlines()
    lines = lines[[n for n, line in enumerate(lines) if line.startswith("SO(3)")][0]:]
    log_at_pi = _numbers(lines[1].split("]")[0])
    assert np.allclose(np.abs(log_at_pi), np.pi * np.array([0.0, 0.6, 0.8]), atol=1e-14)
    assert float(lines[2].rsplit("=", 1)[1]) <= 1e-14
    angles = _numbers(next(line for line in lines if "rotation angle" in line))
    heights = _numbers(next(line for line in lines if "height" in line))
    assert np.allclose(angles, [0.0, 22.5, 45.0, 67.5, 90.0])  # a screw: angle and height linear in t
    assert np.allclose(heights, [0.0, 0.5, 1.0, 1.5, 2.0])
    spline = next(line for line in lines if "hits each one" in line)
    assert _numbers(spline)[0] <= 1e-14
