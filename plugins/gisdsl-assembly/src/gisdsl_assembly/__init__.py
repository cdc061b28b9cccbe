"""Assembly-site actions for gisdsl, as an installable plugin.

Each is a derived action: a copy of manipulate or collaborate with its own name,
configuration predicate and default duration.
"""

from gisdsl.hooks import hookimpl


@hookimpl
def gisdsl_action_kinds(register):
    register("screw", "manipulate", 3, "drive a screw into the item, holding a screwdriver")
    register("press_button", "manipulate", 1, "press a button on the item, bare-handed")
    register("drill", "manipulate", 4, "drill a hole into the item, holding a drill")
    register("hold_and_screw", "collaborate", 3,
             "one agent holds the item in place while the other screws it")
