"""Pydantic validation errors -> cara :class:`~cara.errors.Issue` records.

Each issue names the key path (``robots[0].base.xyz``), the YAML line, what was found and what
was expected, in words a safety engineer writing the file by hand can act on. Works for any
root model (layouts, strategies, training configs, sweeps); fields may be pydantic models or
frozen dataclasses (``cara.envs.config.EnvConfig`` inside a training config).
"""

from __future__ import annotations

import dataclasses
import difflib
import types
import typing
from collections.abc import Sequence

from pydantic import BaseModel, ValidationError

from cara.config.yamlsource import YamlDocument, format_key_path
from cara.errors import Issue

__all__ = ["validation_issues", "model_at", "render_value"]


def render_value(value: object, limit: int = 70) -> str:
    """Short rendering of a value from the file."""
    if isinstance(value, dict):
        text = "a mapping {" + ", ".join(str(k) for k in value) + "}"
    elif isinstance(value, (list, tuple)):
        text = repr(list(value))
        if not isinstance(value, list):
            text = repr(list(value))
    elif value is None:
        text = "nothing (null)"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _unwrap(tp):
    """Strip Annotated and Optional."""
    while True:
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            tp = typing.get_args(tp)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            if len(args) != 1:
                return tp
            tp = args[0]
        else:
            return tp


def _fields(tp) -> dict | None:
    """{field name: annotation} of a pydantic model or dataclass type, else None."""
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return {k: f.annotation for k, f in tp.model_fields.items()}
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        hints = typing.get_type_hints(tp)
        return {f.name: hints[f.name] for f in dataclasses.fields(tp)}
    return None


def model_at(loc: Sequence[str | int], root: type):
    """The model class (or type) found at ``loc`` in the schema of ``root``, or None."""
    tp = root
    for part in loc:
        tp = _unwrap(tp)
        fields = _fields(tp)
        if fields is not None:
            if str(part) not in fields:
                return None
            tp = fields[str(part)]
        elif typing.get_origin(tp) is tuple:
            args = typing.get_args(tp)
            if len(args) == 2 and args[1] is Ellipsis:
                tp = args[0]
            elif isinstance(part, int) and part < len(args):
                tp = args[part]
            else:
                return None
        elif typing.get_origin(tp) is dict:
            tp = typing.get_args(tp)[1]
        else:
            return None
    return _unwrap(tp)


def _allowed_keys(loc: Sequence[str | int], root: type) -> list[str]:
    return list(_fields(model_at(loc, root)) or ())


def _fixed_length(loc: Sequence[str | int], root: type) -> int | None:
    tp = model_at(loc, root)
    if typing.get_origin(tp) is tuple:
        args = typing.get_args(tp)
        if not (len(args) == 2 and args[1] is Ellipsis):
            return len(args)
    return None


def _one(err: dict, root: type) -> tuple[tuple, str, str | None, str | None]:
    """(loc, message, found, expected) of one pydantic error dict."""
    loc = tuple(p for p in err["loc"] if p != "function-after")  # a validator's wrapper
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    msg = err["msg"]
    if kind == "cara":
        return (*loc, *ctx.get("loc", ())), msg, ctx.get("found"), ctx.get("expected")
    if kind in ("extra_forbidden", "unexpected_keyword_argument"):
        key = str(loc[-1])
        allowed = _allowed_keys(loc[:-1], root)
        close = difflib.get_close_matches(key, allowed, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return loc, f"unknown key {key!r}{hint}", repr(key), "one of: " + ", ".join(allowed)
    if kind == "missing":
        if loc and isinstance(loc[-1], int):
            n = _fixed_length(loc[:-1], root)
            return (
                loc[:-1],
                "wrong number of values",
                f"{render_value(value)} ({len(value) if isinstance(value, list) else '?'} values)",
                f"{n} numbers" if n else "more values",
            )
        return loc, f"missing required key {str(loc[-1])!r}", None, f"a value for {loc[-1]!r}"
    if kind in ("too_long", "too_short") and ctx.get("field_type") == "Tuple":
        n = _fixed_length(loc, root)
        if n is not None:
            return (
                loc,
                "wrong number of values",
                f"{render_value(value)} ({ctx.get('actual_length')} values)",
                f"{n} numbers",
            )
        if "min_length" in ctx:
            what = "points" if loc and loc[-1] in ("floor", "polygon", "field") else "items"
            return (
                loc,
                f"too few {what}",
                f"{ctx.get('actual_length')} {what}",
                f"at least {ctx['min_length']} {what}",
            )
        return loc, "too many items", f"{ctx.get('actual_length')}", f"at most {ctx['max_length']}"
    if kind == "literal_error":
        return loc, "not an allowed value", render_value(value), f"one of {ctx.get('expected')}"
    if kind in ("float_type", "float_parsing", "int_type", "int_parsing", "int_from_float"):
        what = "an integer" if kind.startswith("int") else "a number"
        return loc, f"not {what}", render_value(value), what
    if kind == "finite_number":
        return loc, "not a finite number", render_value(value), "a finite number"
    if kind == "greater_than":
        return loc, "out of range", render_value(value), f"a number > {ctx.get('gt')}"
    if kind == "greater_than_equal":
        return loc, "out of range", render_value(value), f"a number >= {ctx.get('ge')}"
    if kind == "less_than":
        return loc, "out of range", render_value(value), f"a number < {ctx.get('lt')}"
    if kind == "less_than_equal":
        return loc, "out of range", render_value(value), f"a number <= {ctx.get('le')}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        keys = _allowed_keys(loc, root)
        exp = "a mapping" + (" with keys " + ", ".join(keys) if keys else "")
        return loc, "wrong type", render_value(value), exp
    if kind in ("tuple_type", "list_type"):
        return loc, "wrong type", render_value(value), "a list [...]"
    if kind in ("string_type", "string_sub_type"):
        return loc, "wrong type", render_value(value), "a text string"
    if kind == "string_pattern_mismatch":
        return (
            loc,
            "not a valid id",
            render_value(value),
            "a letter or _, then letters, digits, _ . - (at most 64 characters)",
        )
    if kind == "string_too_short":
        return loc, "empty text", render_value(value), "a non-empty text"
    if kind in ("path_type", "path_parsing"):
        return loc, "not a file path", render_value(value), "a file path (text)"
    if kind == "value_error":
        return loc, msg.removeprefix("Value error, "), render_value(value), None
    return loc, msg, render_value(value), None


def validation_issues(exc: ValidationError, doc: YamlDocument, root: type) -> list[Issue]:
    """All issues of a pydantic ``ValidationError`` raised validating ``doc.data`` as ``root``."""
    errors = exc.errors(include_url=False)
    locs = [tuple(e["loc"]) for e in errors]
    issues = []
    seen = set()
    for err, loc in zip(errors, locs, strict=True):
        # A tuple whose items failed is also reported as "too short": drop that echo.
        if err["type"] == "too_short" and any(
            other != loc and other[: len(loc)] == loc for other in locs
        ):
            continue
        loc2, message, found, expected = _one(err, root)
        key = (loc2, message)
        if key in seen:
            continue
        seen.add(key)
        issues.append(Issue(format_key_path(loc2), message, found, expected, doc.line(loc2)))
    return issues
