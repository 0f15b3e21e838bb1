"""``posekit demo --plot DIR`` writes one PNG per section, and the gallery in docs/gallery holds the
same figures (so that it cannot go stale silently)."""

import contextlib
import io
from pathlib import Path

import pytest

from posekit.cli import main
from posekit.cli.demo import SECTIONS

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("figures")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["demo", "--plot", str(folder)]) == 0
    return folder, out.getvalue()


def test_one_png_per_section(demo):
    folder, out = demo
    pngs = sorted(folder.iterdir())
    assert {p.stem for p in pngs} == set(SECTIONS) and all(p.suffix == ".png" for p in pngs)
    for p in pngs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert 5_000 < p.stat().st_size < 200_000, p.name
        assert out.count(f"figure: {p}\n") == 1


def test_the_gallery_has_every_section_and_shows_each():
    gallery = DOCS / "gallery"
    assert {p.stem for p in gallery.glob("*.png")} == set(SECTIONS)
    page = (DOCS / "gallery.md").read_text()
    for name in SECTIONS:
        assert f"(gallery/{name}.png)" in page, name
    assert "posekit demo --plot docs/gallery" in page


def test_without_matplotlib_demo_plot_says_what_to_install(tmp_path, monkeypatch, capsys):
    import sys

    for name in [m for m in sys.modules if m.split(".")[0] == "matplotlib"]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    assert main(["demo", "su2", "--plot", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "posekit demo: error: --plot needs matplotlib: pip install 'posekit[plot]'" in err
