"""The behavior-tree data model, BT.CPP v4 XML, and the reference's `.tree` format.

A tree is immutable: `Node`s with a `tag` (the BT.CPP node type for control nodes and
decorators, the model ID for leaves), a `kind` ("Action", "Condition", "Control",
"Decorator", "SubTree", or "Leaf" for a leaf whose kind the file does not say), a `name`
(for synthesized leaves, the PPDDL form of the atom or action they stand for), their
other XML attributes (ports, and the `_skipIf`-style pre- and post-conditions) in order,
and children.  A tree read from XML keeps the rest of its file (`Document`: the root's
attributes, `<include>`s, the `<TreeNodesModel>`, comments, as written), so that writing
it back loses nothing but layout.  This module imports nothing of btsynth's
planning side: it reads any BT.CPP v4 tree, hand-written and Groot2-saved ones included.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import TYPE_CHECKING, Any
from xml.parsers import expat

from bt_runtime.limits import MAX_NODES
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    import numpy as np

CONTROLS = frozenset({
    "Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback", "SequenceWithMemory",
    "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse", "Switch2", "Switch3", "Switch4",
    "Switch5", "Switch6",
})
DECORATORS = frozenset({
    "Inverter", "ForceSuccess", "ForceFailure", "Repeat", "RetryUntilSuccessful",
    "KeepRunningUntilFailure", "Delay", "Timeout", "RunOnce", "Precondition", "LoopInt",
    "LoopDouble", "LoopString", "LoopBool", "SkipUnlessUpdated", "WaitValueUpdate",
})
BUILTIN_LEAVES = {"AlwaysSuccess": "Action", "AlwaysFailure": "Action", "Sleep": "Action",
                  "SetBlackboard": "Action", "UnsetBlackboard": "Action", "Script": "Action",
                  "ScriptCondition": "Condition", "WasEntryUpdated": "Action"}
"""BT.CPP 4.8's built-in leaves (its factory registers them) and their kinds."""
KINDS = ("Action", "Condition", "Control", "Decorator", "SubTree")
LEAF = "Leaf"  # the kind of a leaf neither the file nor BT.CPP's built-ins say
COMMENT = "!--"  # the tag of an `Element` that is a comment (no element can have it)
PRE_CONDITIONS = ("_failureIf", "_successIf", "_skipIf", "_while")
POST_CONDITIONS = ("_onHalted", "_onFailure", "_onSuccess", "_post")
"""The pre- and post-condition attributes, in the order BT.CPP evaluates them."""
_ALIASES = {"Selector": "Fallback", "Not": "Inverter"}  # v3 and common spellings
MAX_DEPTH = 200  # nesting levels read; real trees stay far below, and recursion is safe
BOM = "\ufeff"  # a byte-order mark, which Windows editors put at the start of a file


class TreeError(BtsynthError):
    """A malformed tree file; `str()` is `path:line: error: message`."""

    def __init__(self, message: str, path: str = "", line: int | None = None) -> None:
        super().__init__(message)
        self.message, self.path, self.line = message, path, line

    def __str__(self) -> str:
        where = self.path or "<tree>"
        if self.line:
            where += f":{self.line}"
        return f"{where}: error: {self.message}"


class Status(Enum):
    """What a node returns when ticked: BT.CPP's NodeStatus."""

    IDLE = "IDLE"
    RUNNING = "RUNNING"
    SUCCESS = "SUCCESS"
    FAILURE = "FAILURE"
    SKIPPED = "SKIPPED"  # a pre-condition skipped the node (it stays IDLE)

    def __str__(self) -> str:
        return self.value

    @property
    def code(self) -> int:
        """BT.CPP's number for this status (IDLE 0, RUNNING 1, SUCCESS 2, FAILURE 3,
        SKIPPED 4): how arrays of statuses (`select_all`) store it."""
        return _CODES[self]


IDLE, RUNNING, SUCCESS, FAILURE = Status.IDLE, Status.RUNNING, Status.SUCCESS, Status.FAILURE
SKIPPED = Status.SKIPPED
_CODES = {IDLE: 0, RUNNING: 1, SUCCESS: 2, FAILURE: 3, SKIPPED: 4}


@dataclass(frozen=True, slots=True)
class Node:
    tag: str
    kind: str  # Action | Condition | Control | Decorator | SubTree | Leaf (kind not said)
    name: str = ""
    children: tuple[Node, ...] = ()
    attributes: tuple[tuple[str, str], ...] = ()  # other XML attributes (ports), in order
    line: int | None = field(default=None, compare=False)
    form: str = field(default="", compare=False)  # "Action" when written <Action ID="…"/>
    comments: tuple[str, ...] = field(default=(), compare=False)  # <!-- --> just before it
    closing: tuple[str, ...] = field(default=(), compare=False)  # after its last child

    @property
    def is_leaf(self) -> bool:
        return self.kind in ("Action", "Condition", LEAF)

    def walk(self) -> Iterator[Node]:
        """This node and its descendants, depth first, in tick order."""
        yield self
        for child in self.children:
            yield from child.walk()

    @property
    def label(self) -> str:
        """What a person reads on this node: its name, else its tag."""
        return self.name or self.tag

    @property
    def ports(self) -> tuple[tuple[str, str], ...]:
        """The attributes that are ports: all but the pre- and post-conditions and
        `_autoremap` (BT.CPP's port names start with a letter)."""
        return tuple((k, v) for k, v in self.attributes if k[:1].isalpha())


@dataclass(frozen=True, slots=True)
class Element:
    """An XML element kept as written: the `<TreeNodesModel>`, an `<include>`, anything
    else a file holds beside its trees; a comment is one of tag `COMMENT`, its text as
    written."""

    tag: str
    attributes: tuple[tuple[str, str], ...] = ()
    children: tuple[Element, ...] = ()
    text: str = ""
    line: int | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class Port:
    """A port a `<TreeNodesModel>` declares for a node type."""

    direction: str  # input | output | inout
    name: str
    type: str = ""
    default: str | None = None
    description: str = ""


@dataclass(frozen=True, slots=True)
class Document:
    """What a BT.CPP file holds beside its trees' nodes, so that writing it back loses
    nothing: the root's attributes, each `<BehaviorTree>`'s attributes (its `ID` only when
    the file wrote one), and the root's children in order (a tree by its index, any other
    element, a comment too, as an `Element`).  A comment inside a tree is kept on the node
    it precedes (`Node.comments`), or on its parent after the last child (`Node.closing`);
    a comment outside `<root>` is not kept."""

    attributes: tuple[tuple[str, str], ...]
    trees: tuple[tuple[tuple[str, str], ...], ...]
    parts: tuple[int | Element, ...]
    closing: tuple[tuple[str, ...], ...] = ()  # each tree's comments after its root node


@dataclass(frozen=True, slots=True)
class Tree:
    """A BT.CPP document: its behavior trees by ID, which one runs, and the leaf models.

    `models` are the leaves' (model ID, kind): declared in the file's TreeNodesModel, a
    built-in's, or "Leaf" where nothing says; `guessed` lists those last (a world's
    registration or a model decides their kind, as BT.CPP's factory does).  `document` is
    the file's rest when the tree was read; equality ignores it."""

    trees: tuple[tuple[str, Node], ...]
    main: str
    models: tuple[tuple[str, str], ...] = ()  # (model ID, "Action" | "Condition" | "Leaf")
    guessed: tuple[str, ...] = ()  # model IDs whose kind the file did not say (kind "Leaf")
    document: Document | None = field(default=None, compare=False)

    @property
    def root(self) -> Node:
        return dict(self.trees)[self.main]

    def counts(self) -> dict[str, int]:
        """Nodes of the main tree by kind; "total" counts every node, the root included."""
        result: dict[str, int] = {"total": 0}
        for node in self.root.walk():
            key = node.tag if node.kind in ("Control", "Decorator") else node.kind
            result[key] = result.get(key, 0) + 1
            result["total"] += 1
        return result

    def model(self, ident: str) -> Element | None:
        """The `<TreeNodesModel>` entry of a node type, as written (None: not declared)."""
        for part in self.document.parts if self.document else ():
            if isinstance(part, Element) and part.tag == "TreeNodesModel":
                for entry in part.children:
                    if dict(entry.attributes).get("ID") == ident:
                        return entry
        return None

    def entries(self) -> dict[str, Element]:
        """Every `<TreeNodesModel>` entry by ID (the first where one is written twice), in
        one pass over the file: for a reader that looks up many IDs."""
        found: dict[str, Element] = {}
        for part in self.document.parts if self.document else ():
            if isinstance(part, Element) and part.tag == "TreeNodesModel":
                for entry in part.children:
                    ident = dict(entry.attributes).get("ID")
                    if ident is not None:
                        found.setdefault(ident, entry)
        return found

    def ports(self, ident: str) -> tuple[Port, ...] | None:
        """The ports the `<TreeNodesModel>` declares for a node type (None: no entry)."""
        entry = self.model(ident)
        return None if entry is None else entry_ports(entry)


def entry_ports(entry: Element) -> tuple[Port, ...]:
    """The ports a `<TreeNodesModel>` entry declares."""
    found = []
    for port in entry.children:
        if port.tag in ("input_port", "output_port", "inout_port"):
            attributes = dict(port.attributes)
            found.append(Port(port.tag.removesuffix("_port"), attributes.get("name", ""),
                              attributes.get("type", ""), attributes.get("default"),
                              attributes.get("description", port.text)))
    return tuple(found)


def leaf(kind: str, model_id: str, name: str) -> Node:
    return Node(model_id, kind, name)


def control(tag: str, *children: Node) -> Node:
    return Node(tag, "Decorator" if tag in DECORATORS else "Control", "", tuple(children))


def model_id(text: str, taken: dict[str, str] | None = None) -> str:
    """A BT.CPP model ID (letters, digits, `_`) for a PPDDL form: `(infant-activity
    moving-away)` → `InfantActivity_MovingAway`; `taken` maps IDs to forms to avoid clashes."""
    words = [w for w in re.split(r"[()\s]+", text) if w]
    parts = ["".join(p[:1].upper() + p[1:] for p in re.split(r"[^A-Za-z0-9]+", w) if p)
             for w in words]
    base = "_".join(p for p in parts if p) or "Node"
    if base[0].isdigit():
        base = "N" + base
    if taken is None:
        return base
    candidate, k = base, 2
    while taken.get(candidate, text) != text:
        candidate, k = f"{base}_{k}", k + 1
    taken[candidate] = text
    return candidate


# ---------------------------------------------------------------- BT.CPP v4 XML


def to_xml(tree: Tree) -> str:
    """Serialize as BT.CPP v4 XML, two-space indents.  A tree read from a file is written
    as the file was (its root's attributes, includes and TreeNodesModel, in their order);
    a tree made in code gets compact tags and a TreeNodesModel declaring every leaf."""
    if tree.document is None:
        root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": tree.main})
        for tree_id, node in tree.trees:
            ET.SubElement(root, "BehaviorTree", {"ID": tree_id}).append(_element(node))
        models = ET.SubElement(root, "TreeNodesModel")
        for ident, kind in sorted(tree.models):
            if kind != LEAF:  # a kind nothing said is not declared
                ET.SubElement(models, kind, {"ID": ident})
    else:
        document = tree.document
        attributes = dict(document.attributes)
        if "main_tree_to_execute" in attributes:
            attributes["main_tree_to_execute"] = tree.main
        root = ET.Element("root", attributes)
        for part in document.parts:
            if isinstance(part, Element):
                root.append(_raw(part))
                continue
            ident, node = tree.trees[part]
            written = dict(document.trees[part]) if part < len(document.trees) else {"ID": ""}
            if "ID" in written:
                written["ID"] = ident
            block = ET.SubElement(root, "BehaviorTree", written)
            block.extend(ET.Comment(c) for c in node.comments)
            block.append(_element(node))
            if part < len(document.closing):
                block.extend(ET.Comment(c) for c in document.closing[part])
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode", short_empty_elements=True)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n"


def _element(node: Node) -> ET.Element:
    attributes = {"name": node.name} if node.name else {}
    if node.kind == "SubTree":
        attributes = {"ID": node.name or node.tag}
    elif node.form:
        attributes = {"ID": node.tag, **attributes}
    attributes.update(dict(node.attributes))
    tag = "SubTree" if node.kind == "SubTree" else node.form or node.tag
    element = ET.Element(tag, attributes)
    for child in node.children:
        element.extend(ET.Comment(c) for c in child.comments)
        element.append(_element(child))
    element.extend(ET.Comment(c) for c in node.closing)
    return element


def _raw(part: Element) -> ET.Element[Any]:
    if part.tag == COMMENT:
        return ET.Comment(part.text)
    element = ET.Element(part.tag, dict(part.attributes))
    element.text = part.text or None
    for child in part.children:
        element.append(_raw(child))
    return element


def from_xml(text: str, path: str = "<xml>") -> Tree:
    """Read a BT.CPP v3/v4 XML file (Groot2's included); every attribute is kept.

    The file is read as BT.CPP's XML parser does (text before the root element is
    ignored); what BT.CPP would refuse to run (a decorator without its child, a port its
    node does not have) is read all the same, and refused by the engine."""
    try:
        document = _parse(_tolerate(_skip_leading_text(text.removeprefix(BOM))))
    except _TooDeep as deep:
        raise _too_deep(path, deep.line) from None
    except expat.ExpatError as error:
        raise TreeError(f"not well-formed XML: {expat.ErrorString(error.code)}", path,
                        error.lineno) from None
    if document.tag != "root":
        raise TreeError(f"the document element is <{document.tag}>, not <root>", path,
                        document.line)
    declared: dict[str, str] = {}
    for block in document.children:
        if block.tag == "TreeNodesModel":
            for model in block.children:
                ident = dict(model.attributes).get("ID")
                if model.tag in KINDS and ident:
                    declared[ident] = model.tag
    guessed: set[str] = set()
    trees: list[tuple[str, Node]] = []
    written: list[tuple[tuple[str, str], ...]] = []
    closing: list[tuple[str, ...]] = []
    parts: list[int | Element] = []
    for element in document.children:
        if element.tag != "BehaviorTree":
            parts.append(element)
            continue
        attributes = dict(element.attributes)
        ident = attributes.get("ID") or f"BehaviorTree_{len(trees)}"
        nodes, after = _commented(element.children)
        if len(nodes) != 1:
            raise TreeError(f"BehaviorTree '{ident}' must have exactly one root node, not "
                            f"{len(nodes)}", path, element.line)
        parts.append(len(trees))
        written.append(element.attributes)
        closing.append(after)
        trees.append((ident, _node(*nodes[0][:1], declared, path, guessed, nodes[0][1])))
    if not trees:
        raise TreeError("no <BehaviorTree> in this file", path, document.line)
    ids = [i for i, _ in trees]
    if len(set(ids)) != len(ids):
        twice = next(i for i in ids if ids.count(i) > 1)
        raise TreeError(f"two BehaviorTrees have the ID '{twice}'", path, document.line)
    root_attributes = dict(document.attributes)
    main = root_attributes.get("main_tree_to_execute") or root_attributes.get("main_tree")
    if main is None:
        main = ids[0] if len(ids) == 1 else unreferenced(trees) or ids[0]
    elif main not in ids:
        raise TreeError(f"main_tree_to_execute names '{main}', but the trees are "
                        f"{', '.join(ids)}", path, document.line)
    used = {(n.tag, n.kind) for _, t in trees for n in t.walk() if n.is_leaf}
    models = {(i, k) for i, k in declared.items() if k in ("Action", "Condition")} | used
    return Tree(tuple(trees), main, tuple(sorted(models)), tuple(sorted(guessed)),
                Document(document.attributes, tuple(written), tuple(parts),
                         tuple(closing) if any(closing) else ()))


def includes(tree: Tree, path: str = "<xml>") -> tuple[tuple[str, int | None], ...]:
    """The files `tree`'s document includes, as its `<include path="…"/>`s write them,
    with their lines.  BT.CPP 4 reads a relative path from the including file's folder;
    `ros_pkg` (a path inside a ROS package) needs ROS, which btsynth has not: refused."""
    if tree.document is None:
        return ()
    found: list[tuple[str, int | None]] = []
    for part in tree.document.parts:
        if not isinstance(part, Element) or part.tag != "include":
            continue
        attributes = dict(part.attributes)
        if "ros_pkg" in attributes:
            raise TreeError(f'<include ros_pkg="{attributes["ros_pkg"]}">: a path inside a '
                            "ROS package, which only ROS can find; write the path from this "
                            "file's folder", path, part.line)
        if not attributes.get("path", "").strip():
            raise TreeError("<include> names no file (path=\"…\")", path, part.line)
        found.append((attributes["path"].strip(), part.line))
    return tuple(found)


def with_include_paths(tree: Tree, path: Callable[[str], str]) -> Tree:
    """`tree` with each `<include path="…"/>` of its document written as `path(written)`:
    for a copy of the file in another folder, whose relative paths must start there."""
    if tree.document is None:
        return tree
    parts = tuple(
        replace(part, attributes=tuple((k, path(v.strip()) if k == "path" else v)
                                       for k, v in part.attributes))
        if isinstance(part, Element) and part.tag == "include" else part
        for part in tree.document.parts)
    return replace(tree, document=replace(tree.document, parts=parts))


def with_included(tree: Tree, included: Sequence[tuple[str, Tree]], path: str = "<xml>"
                  ) -> Tree:
    """`tree` with the BehaviorTrees of the files it includes (each `(its path, its tree)`,
    every file once), so that its SubTrees run and draw.  The main tree stays `tree`'s;
    writing it back (`to_xml`) writes the `<include>`s as they were, not the trees they
    bring.  A tree ID two files define is refused, as a file's own twice is."""
    trees = list(tree.trees)
    source = {ident: path for ident, _ in trees}
    models = dict(tree.models)
    for where, child in included:
        for ident, node in child.trees:
            if ident in source:
                raise TreeError(f"BehaviorTree '{ident}' is defined twice: in {source[ident]} "
                                f"and in {where}", path)
            source[ident] = where
            trees.append((ident, node))
        for ident, kind in child.models:
            if models.get(ident, LEAF) == LEAF:  # a file that says the kind decides it
                models[ident] = kind
    guessed = tuple(sorted(i for i in {*tree.guessed, *(g for _, c in included for g in c.guessed)}
                           if models.get(i) == LEAF))
    return replace(tree, trees=tuple(trees), models=tuple(sorted(models.items())),
                   guessed=guessed)


def _skip_leading_text(text: str) -> str:
    """BT.CPP's parser (tinyxml2) ignores text before the root element; expat refuses it.
    Blank it out, keeping the line numbers."""
    start = text.find("<")
    if start <= 0 or not text[:start].strip():
        return text
    return re.sub(r"[^\n]", " ", text[:start]) + text[start:]


_ENTITY = re.compile(r"&(?:amp|lt|gt|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);")


def _tolerate(text: str) -> str:
    """What tinyxml2 (BT.CPP's parser) reads and expat refuses, made well-formed: a bare
    `&` (`a && b` in a script) is a literal `&`, and so is an unknown entity; a `<` inside
    an attribute value (`x < 3`) is a literal `<`.  Well-formed XML is unchanged."""
    out: list[str] = []
    at, n = 0, len(text)
    quote = ""  # inside a tag's quoted value: its quote character
    in_tag = False
    while at < n:
        char = text[at]
        if char == "&":
            entity = _ENTITY.match(text, at)
            out.append(entity.group() if entity else "&amp;")
            at = entity.end() if entity else at + 1
            continue
        if quote:
            if char == quote:
                quote = ""
            out.append("&lt;" if char == "<" else char)
        elif in_tag:
            if char in "\"'":
                quote = char
            elif char == ">":
                in_tag = False
            out.append(char)
        elif char == "<":
            for opening, closing in (("<!--", "-->"), ("<![CDATA[", "]]>"), ("<?", "?>"),
                                     ("<!", ">")):
                if text.startswith(opening, at):
                    end = text.find(closing, at + len(opening))
                    end = n if end < 0 else end + len(closing)
                    out.append(text[at:end])
                    at = end
                    break
            else:
                in_tag = True
                out.append(char)
                at += 1
            continue
        else:
            out.append(char)
        at += 1
    return "".join(out)


def unreferenced(trees: Sequence[tuple[str, Node]]) -> str | None:
    """The tree no SubTree refers to, when several are given without a main one."""
    referenced = {n.name for _, t in trees for n in t.walk() if n.kind == "SubTree"}
    roots = [i for i, _ in trees if i not in referenced]
    return roots[0] if len(roots) == 1 else None


def _commented(elements: tuple[Element, ...]
               ) -> tuple[list[tuple[Element, tuple[str, ...]]], tuple[str, ...]]:
    """The elements that are not comments, each with the comments just before it; and the
    comments after the last."""
    nodes: list[tuple[Element, tuple[str, ...]]] = []
    pending: list[str] = []
    for element in elements:
        if element.tag == COMMENT:
            pending.append(element.text)
        else:
            nodes.append((element, tuple(pending)))
            pending = []
    return nodes, tuple(pending)


def _node(element: Element, declared: dict[str, str], path: str, guessed: set[str],
          comments: tuple[str, ...] = ()) -> Node:
    tag = _ALIASES.get(element.tag, element.tag)
    attributes = dict(element.attributes)
    nodes, closing = _commented(element.children)
    children = tuple(_node(c, declared, path, guessed, said) for c, said in nodes)
    line, form = element.line, ""
    if tag in ("Action", "Condition", "Control", "Decorator") and "ID" in attributes:
        form, tag = tag, attributes.pop("ID")  # the explicit v3 form <Action ID="…"/>
        kind = form
        if form in ("Control", "Decorator") and tag in DECORATORS | CONTROLS:
            kind = "Decorator" if tag in DECORATORS else "Control"
    elif tag == "SubTree":
        ident = attributes.pop("ID", "")
        return Node("SubTree", "SubTree", ident, children, tuple(attributes.items()), line,
                    comments=comments, closing=closing)
    elif tag in CONTROLS:
        kind = "Control"
    elif tag in DECORATORS:
        kind = "Decorator"
    elif tag in declared and declared[tag] != "SubTree":
        kind = declared[tag]
    elif tag in BUILTIN_LEAVES:
        kind = BUILTIN_LEAVES[tag]
    elif children:
        kind = "Control"  # a custom node with children: its kind matters to no reader
    else:
        kind = LEAF  # what BT.CPP's factory, or a world, must say
        guessed.add(tag)
    name = attributes.pop("name", "")
    if kind in ("Action", "Condition") and children:
        raise TreeError(f"leaf '{tag}' has children", path, line)
    return Node(tag, kind, name, children, tuple(attributes.items()), line, form, comments,
                closing)


def _parse(text: str) -> Element:
    """Parse XML with expat into `Element`s with their lines, comments as `COMMENT`s."""
    parser = expat.ParserCreate()
    stack: list[tuple[str, list[tuple[str, str]], list[Element], list[str], int]] = []
    roots: list[Element] = []

    def start(tag: str, attributes: dict[str, str]) -> None:
        if len(stack) > MAX_DEPTH:
            raise _TooDeep(parser.CurrentLineNumber)
        stack.append((tag, list(attributes.items()), [], [], parser.CurrentLineNumber))

    def end(tag: str) -> None:
        name, attributes, children, text, line = stack.pop()
        element = Element(name, tuple(attributes), tuple(children), "".join(text).strip(),
                          line)
        (stack[-1][2] if stack else roots).append(element)

    def data(text: str) -> None:
        if stack:
            stack[-1][3].append(text)

    def comment(text: str) -> None:
        if stack:  # (one before or after <root> is not kept)
            stack[-1][2].append(Element(COMMENT, (), (), text, parser.CurrentLineNumber))

    parser.StartElementHandler = start
    parser.CommentHandler = comment
    parser.EndElementHandler = end
    parser.CharacterDataHandler = data
    parser.Parse(text, True)
    return roots[0]


class _TooDeep(Exception):
    def __init__(self, line: int) -> None:
        self.line = line


def _too_deep(path: str, line: int) -> TreeError:
    return TreeError(f"the tree nests more than {MAX_DEPTH} levels deep here", path, line)


# ---------------------------------------------------------------- the reference's .tree


def to_tree_text(tree: Tree, *, exact: bool = False) -> str:
    """The reference's tab-indented format: `?` fallback, `->` sequence, `(c)` condition,
    `[a]` action, `<!>` not, `|| N` parallel; a leaf by its name (a PPDDL form loses its
    parentheses inside `[a]`).

    `exact` writes what reading back needs to give the same names, model IDs and tree ID:
    where the reader would not (a one-word PPDDL form, which it reads without its
    parentheses; a model ID that is not the one derived from the name; a leaf without a
    name) the leaf's line carries `name="…"` and `ID="…"`, and a tree not called
    `MainTree` gets a first line `# BehaviorTree ID="…"`.  What `.tree` cannot hold at all —
    a port, a pre- or post-condition, another node type, a leaf of unknown kind — is
    refused with its line."""
    lines: list[str] = []
    taken: dict[str, str] = {}
    if exact and tree.main != "MainTree":
        lines.append(f'# BehaviorTree ID="{_quote(tree.main)}"')

    def refuse(node: Node, what: str) -> TreeError:
        return TreeError(f"the .tree format cannot hold {what} of {node.tag}"
                         f"{f' {node.name!r}' if node.name else ''}: convert to .xml instead",
                         line=node.line)

    def emit(node: Node, depth: int) -> None:
        indent = "\t" * depth
        extra = [(k, v) for k, v in node.attributes
                 if not (node.tag == "Parallel" and k in ("success_count", "failure_count"))]
        if extra:
            what = "port" if extra[0][0][:1].isalpha() else "attribute"
            raise refuse(node, f'the {what} {extra[0][0]}="{extra[0][1]}"')
        if node.is_leaf:
            if node.kind == LEAF:
                raise TreeError(f"the .tree format needs each leaf's kind, and the file does "
                                f"not say whether {node.tag} is a Condition or an Action "
                                "(declare it in a <TreeNodesModel>)", line=node.line)
            lines.append(indent + _leaf_text(node, taken, exact))
            return
        symbol = {"Fallback": "?", "Sequence": "->", "Inverter": "<!>"}.get(node.tag)
        if node.tag == "Parallel":
            ports = dict(node.attributes)
            if ports.get("failure_count", "1") != "1":
                raise refuse(node, f'the port failure_count="{ports["failure_count"]}"')
            symbol = f"|| {ports.get('success_count', '1')}"
        if symbol is None or node.kind not in ("Control", "Decorator") or node.name:
            what = f'the name "{node.name}"' if symbol and node.name else f"a {node.tag} node"
            raise refuse(node, what)
        lines.append(indent + symbol)
        for child in node.children:
            emit(child, depth + 1)

    emit(tree.root, 0)
    return "\n".join(lines) + "\n"


def _leaf_text(node: Node, taken: dict[str, str], exact: bool) -> str:
    """A leaf's `.tree` line: `(c)` or `[a]`, and, `exact`, its name and ID where reading
    would differ (`taken` as `from_tree_text` fills it, so that clashing IDs are numbered
    alike)."""
    name = node.name
    inner = (name[1:-1] if _is_form(name) else name) or node.tag
    opening, closing = ("(", ")") if node.kind == "Condition" else ("[", "]")
    text = f"{opening}{inner}{closing}"
    if not exact:
        return text
    notes = []
    if _leaf_name(inner) != name or "]" in inner or ")" in inner:
        notes.append(f'name="{_quote(name)}"')
    key = name or inner
    if model_id(key, dict(taken)) != node.tag:
        notes.append(f'ID="{_quote(node.tag)}"')
    taken[node.tag] = key
    return " ".join([text] + notes)


def _is_form(name: str) -> bool:
    return len(name) >= 2 and name[0] == "(" and name[-1] == ")"


def _leaf_name(inner: str) -> str:
    """The name a `.tree` leaf `(inner)` or `[inner]` stands for: a PPDDL form when it has
    several words, else the word itself (the reference's labels: `(MT)`, `[F+S]`)."""
    return f"({inner})" if " " in inner else inner


def _quote(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


_NOTE = re.compile(r'\s+(ID|name)="((?:[^"\\]|\\.)*)"')
_HEADER = re.compile(r'#\s*BehaviorTree\s+ID="((?:[^"\\]|\\.)*)"\s*$')


def _unquote(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text)


def from_tree_text(text: str, path: str = "<tree>") -> Tree:
    """Read the reference's `.tree` format; a leaf `(c)` or `[a]` is named by what is
    inside (a PPDDL form `(c d)` when it has several words) and gets the model ID derived
    from it, unless the line says `name="…"` or `ID="…"`; `# …` lines are comments,
    `# BehaviorTree ID="…"` names the tree (else `MainTree`)."""
    entries: list[tuple[int, str, int]] = []
    main = "MainTree"
    for number, raw in enumerate(text.removeprefix(BOM).split("\n"), 1):
        if not raw.strip():
            continue
        if raw.strip().startswith("#"):
            header = _HEADER.match(raw.strip())
            if header is not None and not entries:
                main = _unquote(header.group(1))
            continue
        depth = len(raw) - len(raw.lstrip("\t"))
        if depth > MAX_DEPTH:
            raise _too_deep(path, number)
        entries.append((depth, raw.strip(), number))
    if not entries:
        raise TreeError("empty tree", path)
    taken: dict[str, str] = {}
    position = 0

    def parse(depth: int) -> Node:
        nonlocal position
        level, token, number = entries[position]
        if level != depth:
            raise TreeError(f"expected indentation {depth}, found {level}", path, number)
        position += 1
        notes = {k: _unquote(v) for k, v in _NOTE.findall(token)}
        bare = _NOTE.sub("", token).strip()
        for kind, opening, closing in (("Condition", "(", ")"), ("Action", "[", "]")):
            if len(bare) >= 2 and bare.startswith(opening) and bare.endswith(closing):
                name = notes.get("name", _leaf_name(bare[1:-1]))
                key = name or bare[1:-1]
                ident = notes["ID"] if "ID" in notes else model_id(key, taken)
                taken[ident] = key
                return Node(ident, kind, name, line=number)
        if bare == "?":
            tag = "Fallback"
        elif bare == "->":
            tag = "Sequence"
        elif bare == "<!>":
            tag = "Inverter"
        elif bare.startswith("||"):
            tag = "Parallel"
        else:
            raise TreeError(f"unknown node '{token}' (expected ?, ->, <!>, || N, (c) or [a])",
                            path, number)
        children = []
        while position < len(entries) and entries[position][0] > depth:
            children.append(parse(depth + 1))
        attributes: tuple[tuple[str, str], ...] = ()
        if tag == "Parallel":
            count = bare[2:].strip() or "1"
            attributes = (("success_count", count), ("failure_count", "1"))
        if tag == "Inverter" and len(children) != 1:
            raise TreeError(f"<!> must have exactly one child, not {len(children)}", path,
                            number)
        if not children:
            raise TreeError(f"'{token}' has no children", path, number)
        return Node(tag, "Decorator" if tag == "Inverter" else "Control", "",
                    tuple(children), attributes, number)

    root = parse(0)
    if position != len(entries):
        raise TreeError("a second root node", path, entries[position][2])
    used = {(n.tag, n.kind) for n in root.walk() if n.is_leaf}
    return Tree(((main, root),), main, tuple(sorted(used)))


def rename(tree: Tree, main: str) -> Tree:
    """The same tree under another ID (to run it as a SubTree of another document)."""
    return replace(tree, trees=tuple((main if i == tree.main else i, n) for i, n in tree.trees),
                   main=main)


# ---------------------------------------------------------------- one tick, for checking


def select(root: Node, holds: Callable[[Node], bool]
           ) -> tuple[Status, Node | None, dict[int, Status]]:
    """Tick a tree of conditions and actions once, every action reporting RUNNING.

    This is what a synthesized tree does each tick (DESIGN.md §6), and what its verifier,
    `btsynth render --state` and `btsynth diff` need: (root status, the RUNNING action,
    the status of every ticked node by its depth-first number, the root being 0).  Sequence
    and Fallback variants behave alike within one tick; nodes without a one-tick meaning
    (Parallel, Repeat, …) raise `TreeError` — the engine in `engine.py` runs those.
    """
    statuses: dict[int, Status] = {}

    def tick(node: Node, first: int) -> tuple[Status, Node | None]:
        _one_tick(node)
        if node.tag in INSTANT:
            result: tuple[Status, Node | None] = (INSTANT[node.tag], None)
        elif node.kind == "Condition":
            result = (SUCCESS if holds(node) else FAILURE, None)
        elif node.kind == "Action":
            result = (RUNNING, node)
        elif node.tag == "Inverter":
            status, running = tick(node.children[0], first + 1)
            result = ({SUCCESS: FAILURE, FAILURE: SUCCESS}.get(status, status), running)
        elif node.tag in ONE_TICK_CONTROLS:
            stop = FAILURE if "Sequence" in node.tag else SUCCESS
            result = (SUCCESS if stop is FAILURE else FAILURE, None)
            child_first = first + 1
            for child in node.children:
                status, running = tick(child, child_first)
                child_first += sum(1 for _ in child.walk())
                if status is stop or status is RUNNING:
                    result = (status, running)
                    break
        elif node.tag in ("ForceSuccess", "ForceFailure"):
            status, running = tick(node.children[0], first + 1)
            forced = SUCCESS if node.tag == "ForceSuccess" else FAILURE
            result = (status if status is RUNNING else forced, running)
        else:
            raise TreeError(f"a {node.tag} node has no one-tick meaning here", line=node.line)
        statuses[first] = result[0]
        return result

    status, running = tick(root, 0)
    return status, running, statuses


ONE_TICK_CONTROLS = frozenset({"Sequence", "ReactiveSequence", "SequenceWithMemory",
                               "Fallback", "ReactiveFallback"})
INSTANT = {"AlwaysSuccess": SUCCESS, "AlwaysFailure": FAILURE, "Script": SUCCESS,
           "SetBlackboard": SUCCESS, "UnsetBlackboard": SUCCESS}
"""Built-in leaves that finish at once, whatever the blackboard (for one tick's checking,
what they write is not read)."""


def expanded(tree: Tree, path: str = "", max_nodes: int = MAX_NODES) -> Node:
    """The main tree with each SubTree replaced by the tree it names, as BT.CPP's factory
    builds it: what one tick of the whole tree ticks (`select` reads no blackboard, so a
    SubTree's remapping does not matter to it).  A SubTree naming no tree or containing
    itself, and an expansion past `max_nodes` nodes, are located `TreeError`s."""
    trees = dict(tree.trees)
    count = 0

    def inline(node: Node, stack: tuple[str, ...]) -> Node:
        nonlocal count
        count += 1
        if count > max_nodes:
            raise TreeError(f"the tree has more than {max_nodes:,} nodes with its SubTrees "
                            "expanded", path, node.line)
        if node.kind == "SubTree":
            if node.name not in trees:
                raise TreeError(f"SubTree '{node.name}' is not defined in this file or the "
                                "files it includes", path, node.line)
            if node.name in stack:
                raise TreeError(f"SubTree '{node.name}' contains itself "
                                f"({' → '.join((*stack, node.name))})", path, node.line)
            count -= 1  # the SubTree node is replaced, not kept
            return inline(trees[node.name], (*stack, node.name))
        children = tuple(inline(c, stack) for c in node.children)
        same = all(a is b for a, b in zip(children, node.children))
        return node if same else replace(node, children=children)

    return inline(trees[tree.main], (tree.main,))


def check_one_tick(root: Node, path: str = "") -> None:
    """Refuse, naming its line, a node that `select` cannot evaluate (see `_one_tick`;
    a leaf of undeclared kind aside, which a model may yet declare)."""
    for node in root.walk():
        try:
            if node.kind != LEAF:
                _one_tick(node)
        except TreeError as error:
            raise TreeError(error.message, path, error.line) from None


def _one_tick(node: Node) -> None:
    """Refuse what one tick without a blackboard cannot evaluate: a pre-condition, a
    leaf that reads the blackboard or a clock, a leaf of undeclared kind."""
    guard = next((k for k, _ in node.attributes if k in PRE_CONDITIONS), None)
    if guard is not None:
        raise TreeError(f"{node.tag} has a {guard} condition: checking one tick reads no "
                        "blackboard", line=node.line)
    if node.is_leaf and node.tag in BUILTIN_LEAVES and node.tag not in INSTANT:
        raise TreeError(f"a {node.tag} has no one-tick meaning here (it reads the blackboard "
                        "or a clock)", line=node.line)
    if node.kind == LEAF:
        raise TreeError(f"the file does not say whether {node.tag} is a Condition or an "
                        "Action", line=node.line)


def select_all(root: Node, truth: Callable[[Node], np.ndarray],
               action_of: Callable[[Node], int], n: int) -> tuple[np.ndarray, np.ndarray]:
    """`select` in n states at once: (n,) int8 status codes (`Status.code`) and (n,) int64
    indices of the RUNNING action (`action_of` its leaf; -1 for none).  `truth(leaf)` is
    the (n,) bool truth of a condition.  Within one tick nothing has side effects, so
    ticking every child in every state and keeping what the first deciding child says is
    the same as ticking them in order and stopping."""
    import numpy as np

    ok, fail, run = SUCCESS.code, FAILURE.code, RUNNING.code

    def tick(node: Node) -> tuple[np.ndarray, np.ndarray]:
        none = np.full(n, -1, dtype=np.int64)
        _one_tick(node)
        if node.tag in INSTANT:
            return np.full(n, INSTANT[node.tag].code, np.int8), none
        if node.kind == "Condition":
            return np.where(truth(node), ok, fail).astype(np.int8), none
        if node.kind == "Action":
            return np.full(n, run, np.int8), np.full(n, action_of(node), dtype=np.int64)
        if node.tag == "Inverter":
            status, running = tick(node.children[0])
            swapped = np.where(status == ok, fail, np.where(status == fail, ok, status))
            return swapped.astype(np.int8), running
        if node.tag in ("ForceSuccess", "ForceFailure"):
            status, running = tick(node.children[0])
            forced = ok if node.tag == "ForceSuccess" else fail
            return np.where(status == run, run, forced).astype(np.int8), running
        if node.tag in ONE_TICK_CONTROLS:
            go_on = ok if "Sequence" in node.tag else fail
            status, running = np.full(n, go_on, np.int8), none
            undecided = np.ones(n, dtype=bool)
            for child in node.children:
                child_status, child_running = tick(child)
                decided = undecided & (child_status != go_on)
                status[decided] = child_status[decided]
                running[decided] = child_running[decided]
                undecided &= ~decided
                if not undecided.any():
                    break
            return status, running
        raise TreeError(f"a {node.tag} node has no one-tick meaning here", line=node.line)

    return tick(root)
