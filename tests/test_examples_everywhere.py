"""Every public name of every ``mis_theory`` module has an ``Examples`` section (issue 12).

The examples themselves run as doctests (``--doctest-modules`` in pyproject's pytest
options); this test makes sure none is missing: a public function or class listed in a module's
``__all__`` (in the module that defines it) without one fails, naming it. Methods are not
required to have their own (the class example shows them).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import mis_theory


def _modules() -> list[str]:
    names = ["mis_theory"]
    for info in pkgutil.walk_packages(mis_theory.__path__, "mis_theory."):
        if info.name.rsplit(".", 1)[-1].startswith("_"):
            continue
        names.append(info.name)
    return names


def _missing() -> list[str]:
    missing = []
    for name in _modules():
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue  # constants and re-exported modules
            if getattr(obj, "__module__", name) != name:
                continue  # a re-export: checked in the module that defines it
            doc = inspect.getdoc(obj) or ""
            if "Examples" not in doc:
                missing.append(f"{name}.{attr}")
    return sorted(set(missing))


def test_every_public_name_has_an_examples_section():
    missing = _missing()
    assert not missing, "public names without an Examples section: " + ", ".join(missing)


def test_the_walk_finds_the_package():
    mods = _modules()
    assert "mis_theory.bounds" in mods and "mis_theory.cli.reproduce" in mods
    assert not any(m.rsplit(".", 1)[-1].startswith("_") for m in mods)
