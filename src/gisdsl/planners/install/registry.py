"""The planners gisdsl knows how to build, by name: the recipes of `install.recipes`."""

from __future__ import annotations

from gisdsl.diagnostics import did_you_mean
from gisdsl.planners.install.recipe import Recipe
from gisdsl.planners.install.recipes import RECIPES


class RecipeMissing(LookupError):
    """The name is not a planner gisdsl builds."""


def recipe_names() -> list[str]:
    return list(RECIPES)


def get_recipe(name: str) -> Recipe:
    recipe = RECIPES.get(name)
    if recipe is None:
        guess = did_you_mean(name, list(RECIPES))
        raise RecipeMissing(f"gisdsl has no recipe for `{name}`"
                            + (f"; did you mean `{guess}`?" if guess else "")
                            + f" (it builds: {', '.join(RECIPES)})")
    return recipe


def install_command(name: str) -> str:
    """What a user types to install `name` (shown where the planner is missing)."""
    return f"gisdsl planners install {name}"
