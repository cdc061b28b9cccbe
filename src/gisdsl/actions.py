"""The five action families of the generic planning problem, registered like any plugin."""

from gisdsl.hooks import hookimpl
from gisdsl.vocabulary import BY_NAME, KIND_FAMILIES


@hookimpl
def gisdsl_action_kinds(register):
    for name in KIND_FAMILIES:
        family = BY_NAME[name]
        register(name, name, family.default_duration, family.kind_doc)
