"""Reading scenario YAML into plain Python values, with errors a person can act on.

PyYAML is used with three changes that matter for hand-written files: a parse error names
its line, a repeated key is an error (PyYAML silently keeps the last one), and ``1e-4``
is a float (YAML 1.1 would read it as a string). ``extends`` and overrides are merged
here, remembering which file each key came from so later errors name the right file.

Every YAML a user hands HiDex (scenarios, task folders, rig files) is parsed by ``parse_yaml``,
which also bounds what the document stands for: aliases may not expand to more than
``MAX_VALUES`` values (a "billion laughs" alias bomb is a few lines long), a value may not
contain itself, and nesting stops at ``MAX_DEPTH`` levels.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from hidex.errors import ScenarioError
from hidex.files import UnreadableFile

# YAML 1.2 floats: exponent without a dot ("1e-4") included.
_FLOAT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)


class _StrictLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # libyaml when built in: ~10x faster
    """A safe loader that rejects duplicate keys."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
            seen: set = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if isinstance(key, Mapping | list):
                    continue  # unhashable: the base class reports it
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r}", key_node.start_mark
                    )
                seen.add(key)
        return super().construct_mapping(node, deep)


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))

MAX_VALUES = 1_000_000  # values a document may stand for once its aliases are expanded
MAX_DEPTH = 100  # nested mappings and lists


class DocumentTooLarge(ValueError):
    """A parsed document beyond ``MAX_VALUES`` or ``MAX_DEPTH``, or one that contains itself."""


def check_size(doc: Any, max_values: int = MAX_VALUES, max_depth: int = MAX_DEPTH) -> None:
    """Raise ``DocumentTooLarge`` unless ``doc`` expands to at most ``max_values`` values nested at
    most ``max_depth`` deep. Linear in the distinct objects: a shared (aliased) value is sized once."""
    if not isinstance(doc, dict | list):
        return
    sizes: dict[int, int] = {}
    depths: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[Any, bool]] = [(doc, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        children = list(node.keys()) + list(node.values()) if isinstance(node, dict) else node
        if done:
            active.discard(key)
            inner = [c for c in children if isinstance(c, dict | list)]
            sizes[key] = 1 + len(children) - len(inner) + sum(sizes[id(c)] for c in inner)
            depths[key] = 1 + max((depths[id(c)] for c in inner), default=0)
            if sizes[key] > max_values:
                raise DocumentTooLarge(f"its aliases expand to more than {max_values:,} values")
            if depths[key] > max_depth:
                raise DocumentTooLarge(f"it is nested deeper than {max_depth} levels")
            continue
        if key in sizes:
            continue
        if key in active:
            raise DocumentTooLarge("a value contains itself (an alias to an enclosing value)")
        active.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children if isinstance(c, dict | list) and id(c) not in sizes)


class Origin(NamedTuple):
    """Where a key was written: the file named in errors and the folder its paths resolve from."""

    label: str
    folder: Path


class MergedDict(dict):
    """A mapping assembled from several files; ``origins`` says where each key was written."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.origins: dict[str, Origin] = {}


def parse_yaml(text: str, label: str) -> Any:
    """Parse YAML text; a syntax error becomes a ScenarioError naming ``label`` and the line, and so
    does a document beyond ``check_size``'s bounds."""
    try:
        doc = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
        check_size(doc)
        return doc
    except DocumentTooLarge as exc:
        raise ScenarioError(label, "", f"refused: {exc}") from None
    except RecursionError:
        raise ScenarioError(label, "", f"refused: it is nested deeper than {MAX_DEPTH} levels") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = f"line {mark.line + 1}" if mark is not None else ""
        problem = exc.problem or exc.context or "cannot parse"
        raise ScenarioError(label, line, f"invalid YAML: {problem}") from None
    except yaml.reader.ReaderError as exc:
        what = f"character 0x{exc.character:02x}" if isinstance(exc.character, int) else "a character"
        raise ScenarioError(label, "", f"invalid YAML: {what} at position {exc.position} is not allowed "
                            f"({exc.reason})") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(label, "", "invalid YAML: " + " ".join(str(exc).split())) from None


def read_mapping(path: Path, label: str, record: Callable[[Path], bytes]) -> dict:
    """The top-level mapping of one YAML file (``record`` reads it and notes it for the hash)."""
    try:
        text = record(path).decode("utf-8-sig")
    except UnreadableFile as exc:
        raise ScenarioError(label, "", str(exc)) from None
    except UnicodeDecodeError:
        raise ScenarioError(label, "", "not a UTF-8 text file") from None
    doc = parse_yaml(text, label)
    if doc is None:
        raise ScenarioError(label, "", "the file is empty; expected a mapping of scenario fields")
    if not isinstance(doc, dict):
        raise ScenarioError(label, "", f"expected a mapping of scenario fields at the top, got {type(doc).__name__}")
    return doc


def merge(
    base: Mapping,
    top: Mapping,
    base_origin: Origin | None,
    top_origin: Origin,
    deep_keys: Collection[str] | None = None,
) -> MergedDict:
    """``top`` over ``base``: nested mappings merge key by key, anything else is replaced.

    ``deep_keys`` limits the key-by-key merge to those keys at this level (others are
    replaced whole); None merges every nested mapping. ``base_origin`` None means "the
    file being read", which needs no note.
    """
    out = MergedDict()
    for key, value in base.items():
        out[key] = value
        origin = _origin_of(base, key, base_origin)
        if origin is not None:
            out.origins[key] = origin
    for key, value in top.items():
        origin = _origin_of(top, key, top_origin)
        deep = deep_keys is None or key in deep_keys
        if deep and isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value, out.origins.get(key), origin)
        else:
            out[key] = value
        out.origins[key] = origin
    return out


def _origin_of(mapping: Mapping, key: str, default: Origin | None) -> Origin | None:
    return getattr(mapping, "origins", {}).get(key, default)


def apply_overrides(doc: dict, overrides: Mapping[str, Any], origin: Origin) -> MergedDict:
    """Set dotted keys (``planner.seed``) in ``doc``; intermediate mappings are created as needed."""
    nested: dict = {}
    for dotted, value in overrides.items():
        keys = str(dotted).split(".")
        if not all(keys):
            raise ScenarioError(origin.label, str(dotted), "an override key is a dotted path like planner.seed")
        node = nested
        for key in keys[:-1]:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise ScenarioError(origin.label, str(dotted), "conflicts with another override")
        node[keys[-1]] = value
    return merge(doc, nested, None, origin)
