"""HiDex: hierarchical contact-exploration planning for dexterous manipulation.

The Python API (``hidex.api``): ``load``, ``solve``, ``verify``, ``execute`` and the ``Execution``
they return, loaded on first use so ``import hidex`` stays light.
"""

__version__ = "0.1.0"
__all__ = ["Execution", "execute", "load", "solve", "verify"]


def __getattr__(name: str):
    if name in __all__:
        import hidex.api

        return getattr(hidex.api, name)
    raise AttributeError(f"module 'hidex' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
