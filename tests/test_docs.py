"""The documentation site: it builds with no warning, its API reference lists every public name
(and nothing else at a public module's level), and every page is in the navigation.

The site is built once per session (``mkdocs build --strict`` into a temporary directory); the
reference is read back from the Sphinx inventory ``objects.inv`` that mkdocstrings writes.
"""

import importlib
import inspect
import os
import pkgutil
import re
import subprocess
import sys
import zlib
from pathlib import Path
from types import ModuleType

import pytest
import yaml  # PyYAML comes with mkdocs (the docs extra, which the test command installs)

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
# Packages of posekit that are not library modules: the command line is documented as a command.
NOT_API = {"posekit.cli"}



@pytest.fixture(scope="session")
def build(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], Path]:
    site = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1", "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT, capture_output=True, text=True, env=env, check=False,
    )
    return done, site


def public_modules() -> dict[str, ModuleType]:
    """posekit, its subpackages that declare ``__all__`` (and are not shadowed by a name of the
    package at run time), and every module that a public module exports in its ``__all__``."""
    found: dict[str, ModuleType] = {}
    todo = [importlib.import_module("posekit")]
    while todo:
        module = todo.pop()
        if module.__name__ in found or module.__name__ in NOT_API:
            continue
        found[module.__name__] = module
        for name in getattr(module, "__all__", []):
            value = getattr(module, name)
            if inspect.ismodule(value) and value.__name__ == f"{module.__name__}.{name}":
                todo.append(value)
        for info in pkgutil.iter_modules(getattr(module, "__path__", [])):
            path = f"{module.__name__}.{info.name}"
            if info.name.startswith("_") or not info.ispkg or path in NOT_API:
                continue
            sub = importlib.import_module(path)
            if getattr(module, info.name, None) is sub and hasattr(sub, "__all__"):
                todo.append(sub)
    return found


def public_names() -> set[str]:
    """The public modules and the names in their ``__all__``, each under its module's path."""
    modules = public_modules()
    return set(modules) | {f"{path}.{name}" for path, module in modules.items()
                           for name in getattr(module, "__all__", [])}


def inventory(site: Path) -> dict[str, int]:
    """The inventory's names and their priorities (1: where an object is documented, 2: another
    path of the same object)."""
    header, _, body = (site / "objects.inv").read_bytes().partition(
        b"# The remainder of this file is compressed using zlib.\n")
    assert header.startswith(b"# Sphinx inventory version 2\n")
    entries = {}
    for line in zlib.decompress(body).decode().splitlines():
        name, _role, priority, _rest = line.split(" ", 3)
        entries[name] = int(priority)
    return entries


def test_the_strict_build_passes_with_no_warning(build):
    done, _ = build
    log = done.stdout + done.stderr
    warnings = [line for line in log.splitlines() if re.match(r"\s*(WARNING|ERROR)\b", line)]
    assert done.returncode == 0, log
    assert warnings == []


def test_every_public_name_is_in_the_reference(build):
    _, site = build
    missing = sorted(public_names() - set(inventory(site)))
    assert missing == [], f"public names missing from the API reference: {missing}"


def test_the_reference_documents_only_public_names(build):
    """Every object documented at the level of a public module is a public module or a name in
    that module's ``__all__`` (a stale or private name in the reference fails)."""
    _, site = build
    modules, names = public_modules(), public_names()
    documented = {name for name, priority in inventory(site).items()
                  if priority == 1 and (name in modules or name.rpartition(".")[0] in modules)}
    extra = sorted(documented - names)
    assert extra == [], f"documented but not public: {extra}"


def test_a_class_exported_twice_has_its_members_under_both_paths(build):
    """``posekit.rotation.Rotation.from_euler`` resolves as ``posekit.Rotation.from_euler`` does."""
    _, site = build
    names = inventory(site)
    paths: dict[int, list[str]] = {}
    for path, module in public_modules().items():
        for name in module.__all__:
            value = getattr(module, name)
            if inspect.isclass(value):
                paths.setdefault(id(value), []).append(f"{path}.{name}")
    missing = []
    for aliases in paths.values():
        members = {name.removeprefix(path) for path in aliases for name in names
                   if name.startswith(path + ".")}
        missing += [path + member for path in aliases for member in members if path + member not in names]
    assert sorted(missing) == []


def nav_pages(nav: object) -> list[str]:
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, dict):
        return [page for value in nav.values() for page in nav_pages(value)]
    if isinstance(nav, list):
        return [page for item in nav for page in nav_pages(item)]
    return []


def test_every_page_is_in_the_navigation():
    config = yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=yaml.BaseLoader)
    listed = set(nav_pages(config["nav"]))
    pages = {str(path.relative_to(DOCS)) for path in DOCS.rglob("*.md")}
    assert sorted(pages - listed) == [], "pages missing from the nav of mkdocs.yml"
    assert sorted(listed - pages) == [], "nav entries without a page"
