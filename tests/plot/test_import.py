"""``import posekit.plot`` imports no matplotlib; without matplotlib a plot function says what to
install; the package lists its functions."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import posekit

NAMES = {"frames", "trajectory", "rotation_sphere", "gimbal_lock", "half_turn", "mobius", "p3p_histograms",
         "reprojection", "registration", "contour_scene", "plane_scene", "save", "pyplot"}


def test_import_posekit_plot_imports_no_matplotlib():
    code = ("import sys, posekit.plot; from posekit.plot import frames, contour_scene; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'mpl_toolkits')))")
    env = {**os.environ, "PYTHONPATH": str(Path(posekit.__file__).parents[1])}  # the package under test
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env=env).stdout
    assert out.strip() == "[]"


def test_every_function_is_listed():
    import posekit.plot

    assert NAMES <= set(dir(posekit.plot))
    assert set(posekit.plot.__all__) == NAMES


def test_without_matplotlib_the_error_names_the_extra(monkeypatch):
    from posekit.plot import frames

    for name in [m for m in sys.modules if m.split(".")[0] == "matplotlib"]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ImportError, match=r"pip install 'posekit\[plot\]'") as caught:
        frames(np.eye(3))
    assert caught.value.name == "matplotlib"
