"""The recipes of the planners gisdsl builds (`gisdsl planners install NAME`), one module
each; a recipe module exports `RECIPE` and imports nothing of the planner it builds."""

from gisdsl.planners.install.recipes import nextflap, optic, popf, tfd

# by name, in the order `gisdsl planners install` lists them
RECIPES = {recipe.pin.name: recipe for recipe in (popf.RECIPE, optic.RECIPE, tfd.RECIPE,
                                                  nextflap.RECIPE)}

__all__ = ["RECIPES"]
