"""What pickled pydq values are rebuilt by (each class's ``__reduce__`` names one): from their
text and arrays, never from a file, so that a worker elsewhere rebuilds them."""

from . import _pydq


def scenario(text, origin, base_dir, model_text, model_origin):
    """A ``Scenario`` from its text, origin, folder and its model's text."""
    return _pydq.Scenario._from_state(text, origin, base_dir, model_text, model_origin)


def model(text, origin):
    """A ``Model`` from its file's text (a model TOML or a URDF) and where it was read from."""
    return _pydq.Model._from_source(text, origin)


def run(state):
    """A ``Run`` from its arrays, summary and names."""
    return _pydq.Run._from_state(state)


def reference(name, args):
    """A ``Reference`` from the name of its static constructor and its arguments (poses as
    8-tuples, which every pose argument takes)."""
    return getattr(_pydq.Reference, name)(*args)
