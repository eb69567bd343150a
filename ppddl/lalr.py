"""Run the LALR(1) tables Lark computes for `grammar.lark` without importing Lark.

Lark analyses the grammar; importing it and loading its analysis took 40 of the 130 ms a
GoBot compile spends in btsynth (issue 24: `lark` and what it imports, its cache, and the
41 regular expressions of its contextual lexer compiled in every process).  `build` takes
what a parse needs out of a `Lark` object: the parse table, each state's lexer (the
terminals it accepts, in Lark's order, and which names it turns into keywords), and how
each rule's children reach the transformer.  `Tables` runs that: one regular expression of
all terminals, a token stream and a shift-reduce loop that call the transformer's methods
exactly as Lark's inline transformer does, so the AST (spans included) is Lark's.

Where Lark would raise (an unexpected character or token, the end of the text too early)
it raises `Refused` with what Lark's exception says: the parser state, the token (as
Lark's root lexer would read it where the state's lexer reads nothing), what the state
expected and the value on top of the stack; `ppddl.parser` makes its message of either.
A callback's own error propagates as under Lark, at the same token.  So Lark is imported
only to build the tables.  `tests/unit/ppddl/test_lalr.py` compares both on the corpus and
on broken files, ASTs and messages.

How Lark's contextual lexer picks a token, reproduced here: in each parser state only the
terminals the table accepts there are tried, in Lark's order (priority, longest possible
match, longest pattern, name), and the first that matches wins; a name-like match that is
also one of the state's keyword strings (`and`, `:action`) becomes that keyword.  Every
state's order is a sub-sequence of one order of all terminals (`build` checks), so one
expression of all of them in that order finds the state's token whenever its first match
is one the state accepts; otherwise the state's later terminals are tried one by one.
"""

from __future__ import annotations

import marshal
import os
import re
from collections.abc import Callable
from typing import Any

FORMAT = 3
"""Version of the tables' layout; a cached file of another is rebuilt."""

END = "$END"


class Refused(Exception):
    """Where and why the text is not one Lark parses, as Lark's exception would say it.

    `kind` is "character" (no terminal of the grammar matches at `pos`: Lark's
    `UnexpectedCharacters`), "token" (`token` is not one the parser state `state` takes:
    `UnexpectedToken`, with `expected` the terminals Lark names) or "end" (the text ends
    too early: `UnexpectedToken` of `$END`); `previous` is the value on top of the
    parser's stack (a token or what a rule made), None at the start."""

    def __init__(self, kind: str, pos: int, token: Token | None = None, state: int = -1,
                 previous: object = None, expected: frozenset[str] = frozenset()) -> None:
        super().__init__(kind, pos)
        self.kind, self.pos, self.token, self.state = kind, pos, token, state
        self.previous, self.expected = previous, expected


class Token(str):
    """A terminal as written, with where: the attributes of Lark's `Token` the transformer
    reads (lines and columns from 1, offsets from 0, ends exclusive)."""

    __slots__ = ("type", "start_pos", "line", "column", "end_line", "end_column", "end_pos")

    type: str
    start_pos: int
    line: int
    column: int
    end_line: int
    end_column: int
    end_pos: int


def _token(kind: str, value: str, start: int, line: int, column: int, end_line: int,
           end_column: int, end: int) -> Token:
    token = Token(value)
    token.type = kind
    token.start_pos = start
    token.line = line
    token.column = column
    token.end_line = end_line
    token.end_column = end_column
    token.end_pos = end
    return token


# ---------------------------------------------------------------- building, from Lark


def build(lark: Any) -> dict[str, Any]:
    """The tables of a `Lark(…, parser="lalr", lexer="contextual")` object, as plain data
    (marshal writes it).  Raises `ValueError` where the object uses something this parser
    does not reproduce (placeholders, lexer callbacks, a post-lexer, unordered lexers) or
    is not built as the Lark this was written for (1.1-1.3) builds it."""
    try:
        return _build(lark)
    except (AttributeError, KeyError, TypeError) as error:
        raise ValueError(f"this Lark's parser is not one lalr reads: {error!r}") from error


def _build(lark: Any) -> dict[str, Any]:
    options = lark.options
    if options.maybe_placeholders or options.lexer_callbacks or options.postlex is not None:
        raise ValueError("placeholders, lexer callbacks and post-lexers are not reproduced")
    table = lark.parser.parser.parser.parse_table
    contextual = lark.parser.lexer
    order = sorted(lark.lexer_conf.terminals, key=lambda t: (-t.priority, -t.pattern.max_width,
                                                  -len(t.pattern.value), t.name))
    rank = {t.name: i for i, t in enumerate(order)}
    lexers: list[tuple[tuple[str, ...], dict[str, list[tuple[str, str, bool]]]]] = []
    lexer_index: dict[int, int] = {}
    lexer_of: dict[int, int] = {}
    # every state's lexer, and the root lexer Lark tries where a state's finds nothing
    # (to name the token it did not expect), last
    for state, basic in [*((s, contextual.lexers[s]) for s in table.states),
                         (-1, contextual.root_lexer)]:
        if id(basic) not in lexer_index:
            accepted = tuple(t.name for t in basic.scanner.terminals)
            if [rank[n] for n in accepted] != sorted(rank[n] for n in accepted):
                raise ValueError(f"lexer of state {state} is not in the terminals' order")
            unless: dict[str, list[tuple[str, str, bool]]] = {}
            for name, callback in basic.callback.items():
                words = getattr(callback, "scanner", None)
                if words is None:
                    raise ValueError(f"terminal {name} has a callback other than keywords")
                unless[name] = [(w.name, w.pattern.value, "i" in w.pattern.flags)
                                for w in words.terminals]
            lexer_index[id(basic)] = len(lexers)
            lexers.append((accepted, unless))
        if state >= 0:
            lexer_of[state] = lexer_index[id(basic)]
    root = lexer_index[id(contextual.root_lexer)]
    rules: list[Any] = []  # the rules the table reduces by, numbered as met
    number: dict[int, int] = {}
    actions: dict[int, dict[str, int]] = {}
    for state, row in table.states.items():
        codes: dict[str, int] = {}
        for symbol, (action, target) in row.items():
            if action.name == "Shift":
                codes[symbol] = target
                continue
            if id(target) not in number:
                number[id(target)] = len(rules)
                rules.append(target)
            codes[symbol] = ~number[id(target)]
        actions[state] = codes
    keep_all = options.keep_all_tokens
    shapes = []
    for rule in rules:
        expansion = rule.expansion
        include = [(i, not s.is_term and s.name.startswith("_"))
                   for i, s in enumerate(expansion)
                   if keep_all or rule.options.keep_all_tokens
                   or not (s.is_term and s.filter_out)]
        filtered = len(include) < len(expansion) or any(e for _, e in include)
        expand1 = bool(rule.options.expand1) and not rule.alias
        name = rule.alias or rule.options.template_source or rule.origin.name
        shapes.append((str(rule.origin.name), len(expansion), str(name), expand1,
                       include if filtered else None))
    return {
        "format": FORMAT,
        "terminals": [(t.name, t.pattern.to_regexp()) for t in order],
        "strings": {t.name: (t.pattern.value, "i" in t.pattern.flags) for t in order
                    if type(t.pattern).__name__ == "PatternStr"},
        "ignore": sorted(lark.lexer_conf.ignore),
        "lexers": lexers,
        "lexer_of": lexer_of,
        "root": root,
        "actions": actions,
        "rules": shapes,
        "start": table.start_states["start"],
        "end": table.end_states["start"],
    }


def read(path: str, key: tuple[Any, ...]) -> dict[str, Any] | None:
    """The tables cached at `path` for `key`, or None (no file, another key, unreadable)."""
    try:
        with open(path, "rb") as source:
            stored = marshal.load(source)
    except (OSError, EOFError, ValueError, TypeError):
        return None
    if not isinstance(stored, tuple) or len(stored) != 2 or stored[0] != key:
        return None
    data = stored[1]
    return data if isinstance(data, dict) and data.get("format") == FORMAT else None


def write(path: str, key: tuple[Any, ...], data: dict[str, Any]) -> None:
    """Cache `data` for `key` at `path`, atomically; a folder that refuses is no error."""
    temporary = f"{path}.{os.getpid()}.tmp"
    try:
        with open(temporary, "wb") as target:
            marshal.dump((key, data), target)
        os.replace(temporary, path)
    except OSError:
        try:
            os.unlink(temporary)
        except OSError:
            pass


# ---------------------------------------------------------------- running


Callback = Callable[[list[Any]], Any]


class _Lexer:
    """One parser state's lexer: what it accepts, and its keywords."""

    __slots__ = ("order", "accepts", "allowed", "unless", "keywords")

    def __init__(self, order: tuple[str, ...],
                 unless: dict[str, list[tuple[str, str, bool]]], ignore: frozenset[str]
                 ) -> None:
        self.order = order
        self.accepts = frozenset(order)
        # what Lark says it expected where nothing matches
        self.allowed = (self.accepts - ignore) or frozenset({"<END-OF-FILE>"})
        self.unless = unless  # NAME → its keywords in Lark's order, the first that matches
        # the same for an ASCII match, by its lower-case spelling: [(keyword, the exact
        # spelling, or None for any case)]
        self.keywords: dict[str, dict[str, list[tuple[str, str | None]]]] = {}
        for name, words in unless.items():
            folded: dict[str, list[tuple[str, str | None]]] = {}
            for word, spelling, ignore_case in words:
                if not spelling.isascii():
                    break
                folded.setdefault(spelling.lower(), []).append(
                    (word, None if ignore_case else spelling))
            else:
                self.keywords[name] = folded


class Tables:
    """The tables of `build`, ready to parse with one transformer."""

    def __init__(self, data: dict[str, Any], transformer: object) -> None:
        terminals: list[tuple[str, str]] = data["terminals"]
        self.pattern = {name: expression for name, expression in terminals}
        self.rank = {name: i for i, (name, _) in enumerate(terminals)}
        self.master = re.compile("|".join(f"(?P<{n}>{e})" for n, e in terminals))
        self.single: dict[str, re.Pattern[str]] = {}
        # a string terminal: (its text, whether any case matches); ASCII text and ASCII
        # spelling compare without an expression (re's IGNORECASE folds more than ASCII)
        self.strings: dict[str, tuple[str, bool]] = {
            name: (value, fold) for name, (value, fold) in data["strings"].items()}
        self.ignore = frozenset(data["ignore"])
        self.lexers = [_Lexer(tuple(o), u, self.ignore) for o, u in data["lexers"]]
        self.root = self.lexers[data["root"]]
        states = max(data["actions"]) + 1
        self.lexer_of = [self.lexers[0]] * states
        for state, index in data["lexer_of"].items():
            self.lexer_of[state] = self.lexers[index]
        self.actions: list[dict[str, int]] = [{} for _ in range(states)]
        for state, row in data["actions"].items():
            self.actions[state] = row
        self.start: int = data["start"]
        self.end: int = data["end"]
        if set(self.pattern) & set(dir(transformer)):
            raise ValueError("a transformer method named after a terminal is not reproduced")
        self.rules = [(origin, size, _callback(transformer, origin, size, name, expand1,
                                               include))
                      for origin, size, name, expand1, include in data["rules"]]

    def _later(self, lexer: _Lexer, after: str, text: str, pos: int
               ) -> tuple[str, str] | None:
        """The first terminal of `lexer` after `after` in the order that matches at `pos`
        (its text and name), or None."""
        rank = self.rank[after]
        for name in lexer.order:
            if self.rank[name] <= rank:
                continue
            word = self.strings.get(name)
            if word is not None:
                value, fold = word
                piece = text[pos:pos + len(value)]
                if not fold:
                    if piece == value:
                        return piece, name
                    continue
                if piece.isascii() and value.isascii():
                    if piece.lower() == value.lower():
                        return piece, name
                    continue
            expression = self.single.get(name)
            if expression is None:
                expression = self.single[name] = re.compile(self.pattern[name])
            match = expression.match(text, pos)
            if match is not None:
                return match.group(), name
        return None

    def parse(self, text: str) -> Any:
        """What the transformer makes of `start`; `Refused` where Lark would raise."""
        master = self.master.match
        ignore = self.ignore
        lexer_of = self.lexer_of
        actions = self.actions
        rules = self.rules
        end_state = self.end
        states = [self.start]
        values: list[Any] = []
        pos, line, line_start, length = 0, 1, 0, len(text)
        while True:
            if pos < length:
                lexer = lexer_of[states[-1]]
                match = master(text, pos)
                if match is None:
                    raise Refused("character", pos, state=states[-1])
                kind = match.lastgroup
                assert kind is not None
                if kind in lexer.accepts:
                    value = match.group()
                else:
                    found = self._later(lexer, kind, text, pos)
                    if found is None:
                        raise self._unexpected(lexer, match, text, pos, line, line_start,
                                               states[-1], values)
                    value, kind = found
                newlines = value.count("\n")
                start, start_line, column = pos, line, pos - line_start + 1
                pos += len(value)
                if newlines:
                    line += newlines
                    line_start = start + value.rindex("\n") + 1
                if kind in ignore:
                    continue
                if kind in lexer.unless:
                    kind = self._keyword(lexer, kind, value)
                token: Any = _token(kind, value, start, start_line, column, line,
                                    pos - line_start + 1, pos)
                at_end = False
            else:
                kind, token, at_end = END, None, True
            row = actions[states[-1]]
            while True:
                code = row.get(kind)
                if code is None:
                    raise Refused("end" if at_end else "token", pos, token, states[-1],
                                  values[-1] if values else None,
                                  frozenset(s for s in row if s.isupper()))
                if code >= 0:
                    if at_end:
                        raise ValueError("the table shifts the end of the text")
                    states.append(code)
                    values.append(token)
                    break
                origin, size, callback = rules[~code]
                if size:
                    children = values[-size:]
                    del values[-size:]
                    del states[-size:]
                else:
                    children = []
                result = callback(children)
                state = actions[states[-1]][origin]
                states.append(state)
                values.append(result)
                if at_end and state == end_state:
                    return result
                row = actions[state]

    def _keyword(self, lexer: _Lexer, kind: str, value: str) -> str:
        """The keyword of `lexer` that `value`, a match of terminal `kind`, spells (Lark's
        first in its order that matches all of it), else `kind`."""
        words = lexer.keywords.get(kind)
        if words is not None and value.isascii():
            for word, exact in words.get(value.lower(), ()):
                if exact is None or exact == value:
                    return word
            return kind
        for word, _, _ in lexer.unless[kind]:
            expression = self.single.get(word)
            if expression is None:
                expression = self.single[word] = re.compile(self.pattern[word])
            if expression.fullmatch(value):
                return word
        return kind

    def _unexpected(self, lexer: _Lexer, match: re.Match[str], text: str, pos: int,
                    line: int, line_start: int, state: int, values: list[Any]) -> Refused:
        """What Lark raises where no terminal of the state's lexer matches: the token its
        root lexer (every terminal) finds there, as unexpected, else the character."""
        kind = match.lastgroup
        assert kind is not None
        if kind in self.root.accepts:
            found: tuple[str, str] | None = (match.group(), kind)
        else:
            found = self._later(self.root, kind, text, pos)
        if found is None:
            return Refused("character", pos, state=state)
        value, kind = found
        if kind in self.root.unless:
            kind = self._keyword(self.root, kind, value)
        end_line = line + value.count("\n")
        end_start = pos + value.rindex("\n") + 1 if "\n" in value else line_start
        token = _token(kind, value, pos, line, pos - line_start + 1, end_line,
                       pos + len(value) - end_start + 1, pos + len(value))
        return Refused("token", pos, token, state, values[-1] if values else None,
                       lexer.allowed)


def _callback(transformer: object, origin: str, size: int, name: str, expand1: bool,
              include: list[tuple[int, bool]] | None) -> Callback:
    """What a reduction of one rule calls, as Lark's inline transformer composes it: its
    children filtered (keywords dropped, `_rule`s spliced in), a lone child of a `?rule`
    passed up, else the transformer's method.  A `_rule` without one gives its children
    (its parent splices them); another rule without one would be a Lark `Tree`, which this
    parser does not make: `ValueError` (then Lark parses)."""
    method: Callback | None = getattr(transformer, name, None)
    if method is None:
        if origin.startswith("_") and not expand1:
            method = _children
        elif not expand1 or (size if include is None else len(include)) != 1 or any(
                splice for _, splice in include or ()):
            raise ValueError(f"rule {origin} has no method and may have several children: "
                             "Lark would make a Tree")
        else:
            method = _children  # never called: a lone child is passed up
    call = method
    if expand1:
        def call(children: list[Any], method: Callback = method) -> Any:
            return children[0] if len(children) == 1 else method(children)
    if include is None:
        return call
    spec = tuple(include)

    def filtered(children: list[Any], call: Callback = call) -> Any:
        kept: list[Any] | None = None
        for i, splice in spec:
            if kept is None:
                # a list the rule starts with is taken over, not copied: a long `thing*`
                # is a left-recursive rule, each reduction adding one item (as Lark does)
                kept = children[i] if splice else [children[i]]
            elif splice:
                kept.extend(children[i])
            else:
                kept.append(children[i])
        return call([] if kept is None else kept)
    return filtered


def _children(children: list[Any]) -> list[Any]:
    return children

