"""Safe XML in, stable XML out, with the line number of every element for error messages.

Reading goes through ``defusedxml``'s SAX parser with DTDs, entities and external references
forbidden (no entity expansion, no file or network access: a billion-laughs or XXE file is
refused at its DOCTYPE line). Writing is our own small pretty-printer, so the same document
always gives the same bytes (attributes in the order given, two-space indent, LF, UTF-8).

    >>> root = parse_xml(b"<A x='1'><B>text</B></A>", "demo.xml")
    >>> root.children[0].tag, root.children[0].line
    ('B', 1)
"""

from __future__ import annotations

import os
import xml.sax
import xml.sax.handler
from dataclasses import dataclass, field
from xml.sax.saxutils import escape, quoteattr

import defusedxml
import defusedxml.sax

from repertoire.errors import RepertoireError
from repertoire.validation import read_bytes, shown

MAX_BYTES = 16 * 1024 * 1024  # a behavior database larger than this is not one of ours
#: Deepest element nesting read: programs nest a few levels (a behavior's body, its nodes);
#: the tree is walked recursively later, so a 100,000-deep file is refused while parsing.
MAX_DEPTH = 200


class XmlError(RepertoireError):
    """An XML file is malformed, unsafe, or not the document expected; names file and line."""


@dataclass
class Element:
    """One XML element: tag, attributes, text (stripped), children, and its line in the file."""

    tag: str
    attrib: dict[str, str] = field(default_factory=dict)
    text: str = ""
    children: list[Element] = field(default_factory=list)
    line: int | None = None

    def find_all(self, tag: str) -> list[Element]:
        """The children with ``tag``."""
        return [c for c in self.children if c.tag == tag]

    def find(self, tag: str) -> Element | None:
        """The first child with ``tag``, or None."""
        return next((c for c in self.children if c.tag == tag), None)

    def child(self, tag: str, *, text: str = "", **attrib: str | None) -> Element:
        """Append and return a new child (attributes in the order given; None values dropped)."""
        element = Element(tag, {k: v for k, v in attrib.items() if v is not None}, text)
        self.children.append(element)
        return element


class _Builder(xml.sax.handler.ContentHandler):
    def __init__(self) -> None:
        super().__init__()
        self.stack: list[Element] = []
        self.root: Element | None = None
        self.locator: xml.sax.xmlreader.Locator | None = None
        self._text: list[list[str]] = []

    def setDocumentLocator(self, locator: xml.sax.xmlreader.Locator) -> None:
        self.locator = locator

    def line(self) -> int | None:
        return self.locator.getLineNumber() if self.locator is not None else None

    def startElement(self, name: str, attrs: xml.sax.xmlreader.AttributesImpl) -> None:
        if len(self.stack) >= MAX_DEPTH:
            raise XmlError(
                f"line {self.line()}: elements nest deeper than {MAX_DEPTH} levels (at most "
                f"{MAX_DEPTH}); this is not a file of ours"
            )
        element = Element(name, dict(attrs.items()), line=self.line())
        if self.stack:
            self.stack[-1].children.append(element)
        else:
            self.root = element
        self.stack.append(element)
        self._text.append([])

    def endElement(self, name: str) -> None:
        element = self.stack.pop()
        element.text = "".join(self._text.pop()).strip()

    def characters(self, content: str) -> None:
        if self._text:
            self._text[-1].append(content)


def parse_xml(data: bytes, source: str) -> Element:
    """Parse ``data`` (from ``source``, for messages) safely into an ``Element`` tree."""
    if len(data) > MAX_BYTES:
        raise XmlError(
            f"{source} is larger than {MAX_BYTES // (1024 * 1024)} MB; not an XML file of ours"
        )
    builder = _Builder()
    try:
        defusedxml.sax.parseString(
            data, builder, forbid_dtd=True, forbid_entities=True, forbid_external=True
        )
    except XmlError as exc:
        raise XmlError(f"{source}: {exc}") from None
    except xml.sax.SAXParseException as exc:
        raise XmlError(
            f"{source}: line {exc.getLineNumber()}: malformed XML ({exc.getMessage()})"
        ) from None
    except defusedxml.DefusedXmlException as exc:
        at = builder.line()
        where = f"line {at}: " if at else ""
        raise XmlError(
            f"{source}: {where}refused {type(exc).__name__} (DTDs and entities are not allowed; "
            "remove the DOCTYPE)"
        ) from None
    except LookupError as exc:
        raise XmlError(
            f"{source}: declares an encoding Python does not know ({shown(str(exc))}); save it "
            'as UTF-8 with <?xml version="1.0" encoding="UTF-8"?>'
        ) from None
    except (ValueError, UnicodeError, RecursionError) as exc:
        raise XmlError(f"{source}: not readable XML ({shown(str(exc))})") from None
    if builder.root is None:
        raise XmlError(f"{source}: the file holds no XML element")
    return builder.root


def read_xml(path: str | os.PathLike[str], *, what: str) -> Element:
    """Read and parse an XML file; a missing or unreadable file is a one-line ``XmlError``."""
    data = read_bytes(path, what=what, error=XmlError, limit=MAX_BYTES)
    return parse_xml(data, str(path))


def to_xml(root: Element) -> str:
    """The document as text: XML declaration, two-space indent, one element per line."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    _write(root, 0, lines)
    return "\n".join(lines) + "\n"


def _write(element: Element, depth: int, lines: list[str]) -> None:
    pad = "  " * depth
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in element.attrib.items())
    if not element.children:
        if element.text:
            lines.append(f"{pad}<{element.tag}{attrs}>{escape(element.text)}</{element.tag}>")
        else:
            lines.append(f"{pad}<{element.tag}{attrs}/>")
        return
    if element.text:  # mixed content, as the paper's <PRECOND>NAME<VARIABLES>x</VARIABLES>..
        inner: list[str] = []
        for child in element.children:
            _write(child, 0, inner)
        lines.append(
            f"{pad}<{element.tag}{attrs}>{escape(element.text)}{''.join(inner)}</{element.tag}>"
        )
        return
    else:
        lines.append(f"{pad}<{element.tag}{attrs}>")
    for child in element.children:
        _write(child, depth + 1, lines)
    lines.append(f"{pad}</{element.tag}>")
