"""The YAML loader of every sbwopt file: safe, bounded, YAML 1.2 scalars.

Built on pyyaml's safe constructor (no Python object tags), reading events
from libyaml's C parser where pyyaml has it (else the pure-Python one), and
composing the node tree in Python with these changes:

* **Aliases within a budget.** Each alias counts the nodes of the subtree it
  repeats; more than :data:`MAX_ALIAS_NODES` in one file is refused while the
  node tree is composed, before any Python object is built, so a "billion
  laughs" file ends in milliseconds.  An alias to a node that is still open
  (a recursive structure) is refused too.
* **Depth and size.** Collections nested more than :data:`MAX_DEPTH` deep
  are refused (no ``RecursionError``), and so are files of more than
  :data:`MAX_NODES` nodes or :data:`MAX_YAML_BYTES` characters.
* **Duplicate keys** in a mapping are an error naming the key and both lines.
* **YAML 1.2 core scalars.** ``true``/``false`` (any case as the spec lists)
  are booleans, ``null``/``~``/empty is null, decimal integers and decimal or
  scientific floats (``.inf``, ``.nan``) are numbers; everything else is a
  string: ``yes``/``no``/``on``/``off``, sexagesimal ``3:20``, dates, ``0x1F``
  and merge keys ``<<``.  An integer with a leading zero (``0755``) stays the
  string ``"0755"``, so an id keeps its text and a number field still reads it
  as 755.

Every problem raises :class:`~sbwopt.errors.InputFileError` located at the
file's physical line (comments and blank lines counted).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Hashable
from typing import Any, cast

import yaml
from yaml.composer import Composer
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.loader import SafeLoader
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.resolver import Resolver

from ._validation import excerpt
from .errors import InputFileError

__all__ = [
    "SbwoptLoader",
    "parse_yaml",
    "MAX_ALIAS_NODES",
    "MAX_DEPTH",
    "MAX_NODES",
    "MAX_YAML_BYTES",
    "MAX_INT_DIGITS",
]

#: most nodes all aliases of one file may repeat together
MAX_ALIAS_NODES = 10_000
#: deepest nesting of sequences and mappings
MAX_DEPTH = 64
#: largest YAML file read, bytes
MAX_YAML_BYTES = 4 * 1024 * 1024
#: most nodes (scalars, lists, mappings) of one file, aliases not counted
MAX_NODES = 50_000
#: most digits of an integer scalar (longer ones are refused, not rounded)
MAX_INT_DIGITS = 18

_DEPTH_FIX = "flatten the structure; sbwopt files need a few levels only"
_INT = re.compile(r"[-+]?(?:0|[1-9][0-9]*)")
#: implicit floats: a dot or an exponent is needed, so "0755" stays a string
_FLOAT = re.compile(
    r"[-+]?(?:\.[0-9]+|[0-9]+\.[0-9]*)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?[0-9]+[eE][-+]?[0-9]+"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)"
)
#: what an explicit !!float may hold
_FLOAT_TEXT = re.compile(rf"{_FLOAT.pattern}|[-+]?[0-9]+")
_BOOL = re.compile(r"true|True|TRUE|false|False|FALSE")
_NULL = re.compile(r"~|null|Null|NULL|")


class _LimitError(yaml.MarkedYAMLError):
    """A file over one of the loader's limits (aliases, depth); ``fix`` says what to do."""

    def __init__(self, problem: str, mark, fix: str):
        super().__init__(None, None, problem, mark)
        self.fix = fix


if getattr(yaml, "__with_libyaml__", False):
    from yaml._yaml import CParser as _EventParser
else:  # pragma: no cover - pyyaml built without libyaml
    from yaml.parser import Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    # one name, two definitions: mypy cannot tell that only one branch runs
    class _EventParser(Reader, Scanner, Parser):  # type: ignore[no-redef]
        """The pure-Python reader, scanner and parser: a stream of YAML events."""

        def __init__(self, stream):
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)


class SbwoptLoader(Composer, _EventParser, SafeConstructor, Resolver):
    """Safe loader with an alias budget, depth and size limits, duplicate-key errors, 1.2 scalars.

    The events come from ``_EventParser``; composing (this class's
    :meth:`compose_node` and pyyaml's ``Composer``), resolving and
    constructing are pyyaml's Python code, so the limits hold for either parser.
    """

    yaml_implicit_resolvers: dict = {}

    def __init__(self, stream: str) -> None:
        _EventParser.__init__(self, stream)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self._nodes = 0
        self._depth = 0
        self._alias_nodes = 0
        self._sizes: dict[int, int] = {}

    # ----------------------------------------------------------- composing
    def compose_document(self):
        try:
            return super().compose_document()
        finally:
            self._sizes = {}

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.get_event()
            node = self.anchors.get(event.anchor)
            if node is None:
                raise yaml.composer.ComposerError(
                    None, None, f"found undefined alias {excerpt(event.anchor)}", event.start_mark
                )
            size = self._sizes.get(id(node))
            if size is None:
                raise _LimitError(
                    f"alias {excerpt(event.anchor)} refers to a node that "
                    "contains it (a recursive structure)",
                    event.start_mark,
                    "remove the alias",
                )
            self._alias_nodes += size
            if self._alias_nodes > MAX_ALIAS_NODES:
                raise _LimitError(
                    f"aliases repeat more than {MAX_ALIAS_NODES} nodes",
                    event.start_mark,
                    "write the values out instead of repeating large structures with aliases",
                )
            return node
        event = self.peek_event()
        if isinstance(event, yaml.CollectionStartEvent):
            if self._depth >= MAX_DEPTH:
                raise _LimitError(
                    f"nested more than {MAX_DEPTH} levels deep", event.start_mark, _DEPTH_FIX
                )
            self._depth += 1
            try:
                node = super().compose_node(parent, index)
            finally:
                self._depth -= 1
        else:
            node = super().compose_node(parent, index)
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise _LimitError(
                f"more than {MAX_NODES} nodes",
                node.start_mark,
                "split the file; a catalogue this large is better kept as CSV",
            )
        self._sizes[id(node)] = self._size(node)
        return node

    def _size(self, node) -> int:
        if isinstance(node, ScalarNode):
            return 1
        if isinstance(node, SequenceNode):
            return 1 + sum(self._sizes[id(child)] for child in node.value)
        return 1 + sum(self._sizes[id(k)] + self._sizes[id(v)] for k, v in node.value)

    # --------------------------------------------------------- constructing
    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Hashable, Any]:
        if isinstance(node, MappingNode):
            first_line: dict[Hashable, int] = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    seen = key in first_line
                except TypeError:
                    raise ConstructorError(
                        "while constructing a mapping",
                        node.start_mark,
                        "found a key that is not a scalar",
                        key_node.start_mark,
                    ) from None
                if seen:
                    raise ConstructorError(
                        None,
                        None,
                        f"duplicate key {excerpt(key)} (first on line {first_line[key] + 1})",
                        key_node.start_mark,
                    )
                first_line[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        text = self.construct_scalar(node)
        if not _INT.fullmatch(text):
            raise ConstructorError(
                None, None, f"not a decimal integer: {excerpt(text)}", node.start_mark
            )
        if len(text.lstrip("+-")) > MAX_INT_DIGITS:
            raise ConstructorError(
                None,
                None,
                f"integer with more than {MAX_INT_DIGITS} digits: {excerpt(text)}",
                node.start_mark,
            )
        return int(text)

    def construct_yaml_float(self, node):
        text = self.construct_scalar(node)
        if not _FLOAT_TEXT.fullmatch(text):
            raise ConstructorError(None, None, f"not a number: {excerpt(text)}", node.start_mark)
        return float(text.lower().replace(".inf", "inf").replace(".nan", "nan"))

    def construct_yaml_bool(self, node):
        text = self.construct_scalar(node)
        if not _BOOL.fullmatch(text):
            raise ConstructorError(
                None, None, f"not true or false: {excerpt(text)}", node.start_mark
            )
        return text.lower() == "true"


def _refuse_tag(loader: SbwoptLoader, node) -> None:
    raise ConstructorError(
        None, None, f"the tag {excerpt(node.tag)} is not used in sbwopt files", node.start_mark
    )


def _add_constructor(tag: str, constructor: Callable[[SbwoptLoader, Node], object]) -> None:
    """Build the nodes tagged ``tag`` with ``constructor`` in :class:`SbwoptLoader`."""
    # pyyaml's stubs accept only pyyaml's own loader classes as the constructor's first argument
    SbwoptLoader.add_constructor(tag, cast("Callable[[SafeLoader, Node], object]", constructor))


for _tag in ("timestamp", "binary", "omap", "pairs", "set"):
    _add_constructor(f"tag:yaml.org,2002:{_tag}", _refuse_tag)
_add_constructor("tag:yaml.org,2002:int", SbwoptLoader.construct_yaml_int)
_add_constructor("tag:yaml.org,2002:float", SbwoptLoader.construct_yaml_float)
_add_constructor("tag:yaml.org,2002:bool", SbwoptLoader.construct_yaml_bool)


def _whole(pattern: re.Pattern) -> re.Pattern:
    """The pattern anchored at both ends (the resolver calls ``match``, not ``fullmatch``)."""
    return re.compile(rf"(?:{pattern.pattern})\Z")


SbwoptLoader.add_implicit_resolver("tag:yaml.org,2002:bool", _whole(_BOOL), list("tTfF"))
SbwoptLoader.add_implicit_resolver("tag:yaml.org,2002:int", _whole(_INT), list("-+0123456789"))
SbwoptLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _whole(_FLOAT), list("-+.0123456789")
)
SbwoptLoader.add_implicit_resolver("tag:yaml.org,2002:null", _whole(_NULL), ["~", "n", "N", ""])


def parse_yaml(text: str, source: str, what: str = "YAML file") -> object:
    """Parse YAML text with :class:`SbwoptLoader`.

    Parameters
    ----------
    text : str
        The file's content.
    source : str
        The file's name as shown in messages.
    what : str
        What the file is ("catalogue", "study file").

    Returns
    -------
    object
        The document (None for an empty one).

    Raises
    ------
    InputFileError
        For a syntax error, a limit passed, a duplicate key or a scalar of a
        wrong explicit tag; ``where`` is ``"<source>: line <n>"`` (physical
        line, 1-based).
    """
    if len(text) > MAX_YAML_BYTES:
        raise InputFileError(
            f"the {what} has {len(text)} characters, more than the "
            f"{MAX_YAML_BYTES} a YAML file may have",
            source,
            "split it into several files",
        )
    loader = None
    try:
        loader = SbwoptLoader(text)
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        raise _located(exc, source, text) from None
    except (ValueError, TypeError, AttributeError, OverflowError) as exc:  # defensive
        raise InputFileError(
            f"YAML error: a value cannot be read ({type(exc).__name__})",
            source,
            "remove explicit tags such as !!float",
        ) from None
    except RecursionError:  # defensive: the depth limit stops nesting long before
        raise InputFileError(
            f"YAML error: nested too deep (at most {MAX_DEPTH} levels)", source, "flatten the file"
        ) from None
    finally:
        if loader is not None:
            loader.dispose()


def _located(exc: yaml.YAMLError, source: str, text: str) -> InputFileError:
    mark = getattr(exc, "problem_mark", None)
    position = getattr(exc, "position", None)
    if mark is not None:
        where = f"{source}: line {mark.line + 1}"
    elif isinstance(position, int):  # a reader error: a bad character
        where = f"{source}: line {text.count(chr(10), 0, position) + 1}"
    else:
        where = source
    problem = str(getattr(exc, "problem", None) or getattr(exc, "reason", None) or "invalid YAML")
    if len(problem) > 120:
        problem = problem[:117] + "..."
    if isinstance(exc, _LimitError):
        return InputFileError(f"YAML refused: {problem}", where, exc.fix)
    if "nesting depth" in problem:  # libyaml's own limit, met first in flow style
        return InputFileError(
            f"YAML refused: nested more than {MAX_DEPTH} levels deep", where, _DEPTH_FIX
        )
    if problem.startswith("duplicate key"):
        return InputFileError(
            f"YAML error: {problem}", where, "give each key once; merge the two entries"
        )
    if isinstance(exc, ConstructorError):
        return InputFileError(
            f"YAML error: {problem}",
            where,
            "fix the value on that line; quote it to make it a string",
        )
    return InputFileError(
        f"YAML syntax error: {problem}", where, "fix the indentation or quoting on that line"
    )
