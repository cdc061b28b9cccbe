"""The planners gisdsl knows how to build, by name, each a recipe module loaded only when
it is asked for (importing a recipe costs nothing, but a missing one must not break the
others)."""

from __future__ import annotations

import importlib

from gisdsl.planners.install.recipe import Recipe

# name -> the module that exports RECIPE
RECIPES = {
    "popf": "gisdsl.planners.install.popf",
    "optic": "gisdsl.planners.install.optic",
    "tfd": "gisdsl.planners.install.tfd",
    "nextflap": "gisdsl.planners.install.nextflap",
}


class RecipeMissing(LookupError):
    """The name is not a planner gisdsl builds, or its recipe is not written yet."""


def recipe_names() -> list[str]:
    return list(RECIPES)


def get_recipe(name: str) -> Recipe:
    module = RECIPES.get(name)
    if module is None:
        from gisdsl.diagnostics import did_you_mean

        guess = did_you_mean(name, list(RECIPES))
        raise RecipeMissing(f"gisdsl has no recipe for `{name}`"
                            + (f"; did you mean `{guess}`?" if guess else "")
                            + f" (it builds: {', '.join(RECIPES)})")
    try:
        loaded = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name != module:
            raise
        raise RecipeMissing(f"`{name}`: recipe not written yet ({module})") from None
    recipe = getattr(loaded, "RECIPE", None)
    if not isinstance(recipe, Recipe):
        raise RecipeMissing(f"`{name}`: {module} does not export RECIPE")
    return recipe


def install_command(name: str) -> str:
    """What a user types to install `name` (shown where the planner is missing)."""
    return f"gisdsl planners install {name}"
