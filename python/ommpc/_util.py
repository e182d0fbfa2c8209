"""Helpers shared by the pure-Python modules (not public)."""


def export(module_name, namespace, source, names):
    """Copy ``names`` from the compiled submodule ``source`` into ``namespace`` and make their
    ``__module__`` the public module (so that help() and repr() name ommpc.X, not _ommpc)."""
    for name in names:
        obj = getattr(source, name)
        try:
            obj.__module__ = module_name
        except (AttributeError, TypeError):
            pass
        namespace[name] = obj
