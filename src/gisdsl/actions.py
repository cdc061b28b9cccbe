"""The five action families of the generic planning problem, registered like any plugin."""

from gisdsl.hooks import hookimpl
from gisdsl.model import DEFAULT_DURATIONS

_DOCS = {
    "connect": "join the held item to the assembly at a thing pose",
    "fetch": "bring an item with no tracked place (a bin, a heap) into an empty hand",
    "discard": "drop the held item where it is no longer tracked",
    "manipulate": "work on an item that lies at a reachable thing pose, holding a tool or nothing",
    "collaborate": "two agents work on one item together, each holding its own thing",
}


@hookimpl
def gisdsl_action_kinds(register):
    for family, doc in _DOCS.items():
        register(family, family, DEFAULT_DURATIONS[family], doc)
