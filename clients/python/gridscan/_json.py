"""JSON read as strictly as gridscan's C++ reader (docs/formats.md, "JSON in general")."""

import json
import math

from .errors import GspError

MAX_DEPTH = 16


class _Float(float):
    """A number written with a fraction or an exponent, which is never an integer."""


def _reject_constant(name):
    raise ValueError(f"{name} is not JSON")


def _depth_ok(value, depth):
    # The root is at depth 0 and each value inside an array or object one deeper than it, so a
    # scalar inside 16 levels of arrays below the root is at 17 and too deep (nlohmann's count).
    if depth > MAX_DEPTH:
        return False
    if isinstance(value, dict):
        return all(_depth_ok(v, depth + 1) for v in value.values())
    if isinstance(value, list):
        return all(_depth_ok(v, depth + 1) for v in value)
    return True


def parse(text, what):
    """The document of `text` (bytes or str); GspError naming `what` for anything not allowed."""
    if isinstance(text, (bytes, bytearray, memoryview)):
        text = bytes(text)
        if b"\0" in text:
            raise GspError(f"{what}: JSON text holds a NUL byte")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as e:
            raise GspError(f"{what}: not valid JSON: not UTF-8 ({e.reason} at byte {e.start})")
    elif "\0" in text:
        raise GspError(f"{what}: JSON text holds a NUL byte")
    if text.startswith("\ufeff"):  # a UTF-8 byte order mark, which nlohmann skips too
        text = text[1:]

    def pairs(items):
        out = {}
        for key, value in items:
            if key in out:
                raise GspError(f'{what}: field "{key}" appears twice in one object')
            out[key] = value
        return out

    try:
        document = json.loads(text, object_pairs_hook=pairs, parse_float=_Float,
                              parse_constant=_reject_constant)
    except RecursionError:
        raise GspError(f"{what}: JSON nests deeper than {MAX_DEPTH} levels") from None
    except (ValueError, TypeError) as e:
        if isinstance(e, GspError):
            raise
        raise GspError(f"{what}: not valid JSON: {e}") from None
    if not _depth_ok(document, 0):
        raise GspError(f"{what}: JSON nests deeper than {MAX_DEPTH} levels")
    _check_strings(document, what)
    return document


def _check_strings(value, what):
    # A lone UTF-16 surrogate (\ud800) decodes in Python but is not Unicode text.
    if isinstance(value, str):
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            raise GspError(f"{what}: not valid JSON: a string holds a lone surrogate") from None
    elif isinstance(value, dict):
        for k, v in value.items():
            _check_strings(k, what)
            _check_strings(v, what)
    elif isinstance(value, list):
        for v in value:
            _check_strings(v, what)


def _describe(value):
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list):
        return "an array"
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _finite_or_inf(value):
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _is_integer(value):
    return isinstance(value, int) and not isinstance(value, bool) and -2**63 <= value < 2**64


class Fields:
    """The fields of one JSON object, each read at most once; finish() rejects the rest."""

    def __init__(self, value, what, path):
        self.what = what
        self.path_ = path
        if not isinstance(value, dict):
            place = "the document" if not path else f'field "{path}"'
            raise GspError(f"{what}: {place}: expected an object, got {_describe(value)}")
        self.value = value
        self.read = set()

    def path(self, key):
        return key if not self.path_ else f"{self.path_}.{key}"

    def fail(self, key, problem):
        raise GspError(f'{self.what}: field "{self.path(key)}": {problem}')

    def get(self, key):
        if key not in self.value:
            self.fail(key, "missing")
        self.read.add(key)
        return self.value[key]

    def number(self, key):
        value = self.get(key)
        if not _is_number(value):
            self.fail(key, f"expected a number, got {_describe(value)}")
        try:
            value = float(value)
        except OverflowError:  # an integer literal past a double's range
            value = math.inf
        if not math.isfinite(value):
            self.fail(key, f"expected a finite number, got {_describe(value)}")
        return value

    def integer(self, key, lo, hi):
        value = self.get(key)
        if not _is_integer(value) or not lo <= value <= hi:
            self.fail(key, f"expected an integer in {lo}..{hi}, got {_describe(value)}")
        return value

    def unsigned(self, key):
        value = self.get(key)
        if not _is_integer(value) or value < 0:
            self.fail(key, f"expected a non-negative integer, got {_describe(value)}")
        return value

    def string(self, key):
        value = self.get(key)
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {_describe(value)}")
        return value

    def numbers(self, key, count):
        value = self.get(key)
        want = f"expected an array of {count} finite numbers"
        if not isinstance(value, list):
            self.fail(key, f"{want}, got {_describe(value)}")
        if len(value) != count:
            self.fail(key, f"{want}, got {len(value)} elements")
        for i, element in enumerate(value):
            if not _is_number(element) or not math.isfinite(_finite_or_inf(element)):
                self.fail(key, f"{want}, element {i} is {_describe(element)}")
        return [float(e) for e in value]

    def object(self, key):
        return Fields(self.get(key), self.what, self.path(key))

    def array(self, key):
        value = self.get(key)
        if not isinstance(value, list):
            self.fail(key, f"expected an array, got {_describe(value)}")
        return value

    def finish(self):
        for key in self.value:
            if key not in self.read:
                self.fail(key, "unknown field (a typo?)")
