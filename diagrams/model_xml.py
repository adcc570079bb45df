"""Reading and rewriting a user's URDF or SDFormat file without changing what Drake reads in it.

Python's ElementTree resolves XML namespaces as it parses: `<drake:rotor_inertia>` comes back as
`{http://drake.mit.edu}rotor_inertia` and is written out as `<ns0:rotor_inertia>`, which Drake's
parsers do not know, so friction, hydroelastic properties, rotor inertias and gear ratios would
silently be lost in any rewritten copy. A file that uses the `drake:` prefix without declaring it
(Drake's own parsers accept that) would not even parse.

This module parses with expat's namespace processing off: a prefixed name stays the plain string
`drake:rotor_inertia`, and an `xmlns:drake` declaration stays an ordinary attribute, so writing
the tree back gives every tag, attribute and namespace declaration exactly as the user wrote
them. Comments and processing instructions inside the root element are kept too.
"""

from __future__ import annotations

import pathlib
import xml.etree.ElementTree as ElementTree
from xml.parsers import expat


class ModelXmlError(ValueError):
    """The file is not well-formed XML."""


def parse(path: pathlib.Path | str) -> ElementTree.ElementTree:
    """The element tree of an XML file, with prefixed names kept as written.

    Raises:
        ModelXmlError: the file is not well-formed XML (the message gives line and column).
    """
    data = pathlib.Path(path).read_bytes()
    return ElementTree.ElementTree(_build(data))


def parse_string(text: str | bytes) -> ElementTree.Element:
    return _build(text.encode() if isinstance(text, str) else text)


def _build(data: bytes) -> ElementTree.Element:
    builder = ElementTree.TreeBuilder(insert_comments=True, insert_pis=True)
    parser = expat.ParserCreate()  # no namespace_separator: no namespace processing
    parser.buffer_text = True
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    parser.CommentHandler = builder.comment
    parser.ProcessingInstructionHandler = builder.pi
    try:
        parser.Parse(data, True)
        return builder.close()
    except expat.ExpatError as error:
        raise ModelXmlError(str(error)) from None
    except AssertionError:  # TreeBuilder: no root element
        raise ModelXmlError("no element found") from None


def write(tree: ElementTree.ElementTree | ElementTree.Element, path: pathlib.Path | str) -> None:
    """Writes the tree as UTF-8 XML; prefixed names and declarations come out as they were read."""
    if isinstance(tree, ElementTree.Element):
        tree = ElementTree.ElementTree(tree)
    tree.write(str(path), encoding="utf-8", xml_declaration=True)


def local_name(tag) -> str:
    """`drake:foo` -> `foo`; `foo` -> `foo` (comments and PIs -> '')."""
    return tag.rsplit(":", 1)[-1] if isinstance(tag, str) else ""
