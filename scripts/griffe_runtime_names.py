"""A Griffe extension for posekit's API reference (``mkdocs.yml`` loads it).

1. A package's name means what it means at run time. ``posekit.estimate`` imports the functions
   ``p3p``, ``pnp`` and ``icp`` eagerly (``posekit.robust`` likewise ``irls`` and ``ransac``), so
   at run time those names are the functions, not the submodules of the same names; Griffe reads
   the source statically and lets a submodule shadow an imported name. For every name whose
   run-time value is not the submodule, the extension puts back an alias to the run-time object,
   so that ``posekit.estimate.pnp`` in the reference is the function, as ``help()`` shows it.
2. A module's ``__all__`` computed at import (``__all__ = sorted(_WHERE)``), which Griffe cannot
   read statically, is taken from the imported module.
3. The docstrings cross-reference in Sphinx's roles (``:func:`mad_scale```), which Markdown
   does not know. Each role becomes an optional cross-reference to the object it names, looked up
   from the docstring's own scope as Python would: a link where the object is in the reference,
   plain code where it is internal.
4. The members of a class exported under several public paths answer to each of them.
"""

import importlib
import inspect
import re
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import griffe

ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|exc|obj):`(~?)(\.?)([\w.]+)`")
# A numpy item line, "name : type" or "a, b : type".
ITEM = re.compile(r"^\s*\**\w+(?:\s*,\s*\w+)*\s+:\s")


class RuntimeNames(griffe.Extension):
    """Names and ``__all__`` as at run time, and Sphinx roles as Markdown cross-references."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        # Run time is the package Griffe reads (src/ of this checkout), not an installed copy.
        root = str(Path(str(pkg.filepath)).parent.parent)
        if root not in sys.path:
            sys.path.insert(0, root)
        for module in _modules(pkg):
            if not module.exports and "__all__" in module.members:
                # An __all__ computed at import (``sorted(_WHERE)``) is read from the module.
                module.exports = list(importlib.import_module(module.path).__all__)
        # Resolve every alias and every role while the submodules are reachable by their paths.
        loader.resolve_aliases(implicit=True, external=False)
        for obj in _objects(pkg):
            if obj.docstring is not None:
                obj.docstring.value = _markdown_roles(obj, obj.docstring.value, loader)
        for parent, name, target_path in list(_shadowed(pkg)):
            target = loader.modules_collection[target_path]
            parent.set_member(name, griffe.Alias(name, target, parent=parent))
        for cls in _objects(pkg):
            if cls.is_class:
                _member_paths(cls)  # type: ignore[arg-type]


def _member_paths(cls: griffe.Class) -> None:
    """Each member of a class exported under several public paths answers to all of them
    (``posekit.rotation.Rotation.from_euler`` as ``posekit.Rotation.from_euler``)."""
    for alias in list(cls.aliases.values()):
        module = alias.parent
        if module is None or not module.is_module or alias.name not in (module.exports or ()):
            continue
        if any(part.startswith("_") for part in alias.path.split(".")):
            continue
        inherited = {name: member.final_target for name, member in cls.inherited_members.items()}
        own = {name: member for name, member in cls.members.items() if not member.is_alias}
        for name, target in {**inherited, **own}.items():
            griffe.Alias(name, target, parent=alias)


def _shadowed(module: griffe.Module) -> Iterator[tuple[griffe.Module, str, str]]:
    """(package, name, path of the run-time object) for each submodule hidden at run time."""
    for name, member in list(module.members.items()):
        if member.is_alias or not member.is_module:
            continue
        yield from _shadowed(member)  # type: ignore[arg-type]
        value = getattr(importlib.import_module(module.path), name, None)
        if value is not None and not inspect.ismodule(value):
            yield module, name, f"{value.__module__}.{value.__qualname__}"


def _modules(module: griffe.Module) -> Iterator[griffe.Module]:
    """The module and every module under it."""
    yield module
    for member in module.members.values():
        if not member.is_alias and member.is_module:
            yield from _modules(member)  # type: ignore[arg-type]


def _objects(obj: griffe.Object) -> Iterator[griffe.Object]:
    """The object and every object defined (not imported) under it."""
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)  # type: ignore[arg-type]


def _markdown_roles(obj: griffe.Object, text: str, loader: griffe.GriffeLoader) -> str:
    """The docstring with its roles as cross-references; in the type of a numpy "name : type"
    line (rendered verbatim as code) a role becomes the bare name."""

    def reference(match: re.Match[str]) -> str:
        return _reference(obj, match, loader)

    return "\n".join(ROLE.sub(_shown if ITEM.match(line) else reference, line)
                     for line in text.split("\n"))


def _shown(match: re.Match[str]) -> str:
    short, _, name = match.groups()
    return name.rpartition(".")[2] if short else name


def _reference(obj: griffe.Object, match: re.Match[str], loader: griffe.GriffeLoader) -> str:
    _, relative, name = match.groups()
    shown = _shown(match)
    found = _lookup(obj, name, relative == ".", loader)
    identifier = found if found is not None else name
    return f'<autoref identifier="{identifier}" optional><code>{shown}</code></autoref>'


def _lookup(obj: griffe.Object, name: str, relative: bool, loader: griffe.GriffeLoader) -> str | None:
    """The canonical path of ``name`` seen from ``obj``: its scopes from the innermost out, then
    the name as an absolute path."""
    scopes: list[griffe.Object] = []
    scope: griffe.Object | None = obj if obj.is_class or obj.is_module else obj.parent
    while scope is not None:
        scopes.append(scope)
        scope = scope.parent
    paths = [f"{s.path}.{name}" for s in scopes] + ([] if relative else [name])
    for path in paths:
        try:
            return str(loader.modules_collection[path].canonical_path)
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            continue
    return None
