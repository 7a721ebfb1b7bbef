"""HiDex: hierarchical contact-exploration planning for dexterous manipulation."""

__version__ = "0.1.0"
