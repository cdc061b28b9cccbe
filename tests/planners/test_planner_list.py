"""The planners gisdsl ships are listed once (planners/builtin.py), their build recipes once
(planners/install/recipes), and the two lists name the same planners."""

from __future__ import annotations

from gisdsl.planners import builtin
from gisdsl.planners.install.recipes import RECIPES
from gisdsl.planners.installed import InstalledProgram


def test_each_installable_module_names_the_backends_its_import_gives():
    for installable in builtin.INSTALLABLE:
        classes = installable.load()
        assert {c.__module__ for c in classes} == {installable.module}
        assert tuple(c.__name__ for c in classes) == installable.names


def test_every_recipe_has_a_backend_and_every_installed_backend_a_recipe():
    installed = {backend.install_name for backend in builtin.builtin_backends()
                 if isinstance(backend, InstalledProgram)}
    assert installed == set(RECIPES)


def test_the_shipped_planners_come_first_with_kairos_the_default():
    names = [backend.name for backend in builtin.builtin_backends()]
    assert names == ["kairos", "lpg", "aries", "popf", "optic", "tfd", "nextflap"]
