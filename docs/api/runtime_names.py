"""A Griffe extension: a package's name means what it means at run time.

``posekit.estimate`` imports the functions ``p3p``, ``pnp`` and ``icp`` eagerly, so at run time
those names are the functions, not the subpackages of the same names. Griffe reads the source
statically and lets a subpackage shadow an imported name. After loading, this extension puts
back, for every name whose run-time value is not the submodule, an alias to the run-time object,
so that ``posekit.estimate.pnp`` in the API reference is the function, as ``help()`` shows it.
"""

import importlib
import inspect
from typing import Any

import griffe


class RuntimeNames(griffe.Extension):
    """Replace a submodule that the package's own import shadows by an alias to the object."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        shadowed = list(_shadowed(pkg))
        if not shadowed:
            return
        # Resolve every alias while the submodules are still reachable by their paths.
        loader.resolve_aliases(implicit=True, external=False)
        for parent, name, target_path in shadowed:
            target = loader.modules_collection[target_path]
            parent.set_member(name, griffe.Alias(name, target, parent=parent))


def _shadowed(module: griffe.Module):  # type: ignore[no-untyped-def]
    """(package, name, path of the run-time object) for each submodule hidden at run time."""
    for name, member in list(module.members.items()):
        if member.is_alias or not member.is_module:
            continue
        yield from _shadowed(member)  # type: ignore[arg-type]
        value = getattr(importlib.import_module(module.path), name, None)
        if value is not None and not inspect.ismodule(value):
            yield module, name, f"{value.__module__}.{value.__qualname__}"
