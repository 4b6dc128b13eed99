"""The bounded arithmetic grammar of description values: numbers, parameter names, `q`, `pi`,
+ - * / ^ and parentheses, numbers becoming exact rationals. Nothing reaches `eval`, `exec` or
`sympify`. A description is input from anyone, so no valid one may make the reader or the
derivation hang: each limit below is far beyond what a robot needs, and a value past one gets a
ModelError naming it.
"""
from __future__ import annotations

import re
from fractions import Fraction

import sympy as sp

from derive.model import ModelError

MAX_EXPRESSION = 256           # characters of one expression
MAX_DEPTH = 32                 # nesting of parentheses, signs and powers in one expression
MAX_EXPONENT = 16              # |n| of an integer power x^n
MAX_TERMS = 1024               # terms of an expression once expanded (bounded while it is read)
MAX_MAGNITUDE = 10 ** 30       # every number, written or computed, is 0 or within [1e-30, 1e30]


_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|([A-Za-z_][A-Za-z0-9_]*)|(\*\*|[-+*/^()]))")


def _tokens(text: str, where: str) -> list:
    if len(text) > MAX_EXPRESSION:
        raise ModelError(f"{where}: expression longer than {MAX_EXPRESSION} characters (the grammar's length limit)")
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ModelError(f"{where}: cannot read {text[pos:]!r} in {text!r}")
        number, name, op = m.groups()
        out.append(("num", number) if number else ("name", name) if name else ("op", "^" if op == "**" else op))
        pos = m.end()
    return out


class Parser:
    """Recursive descent over + - * / ^ ( ) for one field value. Every step returns (value, terms):
    `terms` bounds the number of terms of the value once expanded, so that a power of a long sum is
    refused before anything expands it; every number met is checked against MAX_MAGNITUDE."""

    def __init__(self, text: str, where: str, names, joint_variable):
        self.tokens, self.k, self.where = _tokens(text, where), 0, where
        self.names, self.joint_variable, self.text = names, joint_variable, text
        self.depth = 0

    def parse(self):
        if not self.tokens:
            raise ModelError(f"{self.where}: empty expression")
        value, _ = self.sum()
        if self.k != len(self.tokens):
            raise ModelError(f"{self.where}: unexpected {self.tokens[self.k][1]!r} in {self.text!r}")
        return value

    def peek(self):
        return self.tokens[self.k] if self.k < len(self.tokens) else (None, None)

    def take(self):
        token = self.peek()
        self.k += 1
        return token

    def nested(self, step):
        # every recursion passes here: a bounded depth instead of Python's RecursionError
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ModelError(f"{self.where}: expression nested deeper than {MAX_DEPTH} levels (the grammar's "
                             f"nesting limit)")
        try:
            return step()
        finally:
            self.depth -= 1

    def checked(self, value, terms):
        if terms > MAX_TERMS:
            raise ModelError(f"{self.where}: expression would expand to more than {MAX_TERMS} terms (the grammar's "
                             f"size limit) in {self.text!r}")
        check_magnitude(value, self.where, self.text)
        return value, terms

    def sum(self):
        value, terms = self.product()
        while self.peek() in (("op", "+"), ("op", "-")):
            op = self.take()[1]
            right, more = self.product()
            value, terms = self.checked(value + right if op == "+" else value - right, terms + more)
        return value, terms

    def product(self):
        value, terms = self.unary()
        while self.peek() in (("op", "*"), ("op", "/")):
            op = self.take()[1]
            right, more = self.unary()
            if op == "/" and right == 0:
                raise ModelError(f"{self.where}: division by zero in {self.text!r}")
            value, terms = self.checked(value * right if op == "*" else value / right, terms * more)
        return value, terms

    def unary(self):
        if self.peek() in (("op", "-"), ("op", "+")):
            sign = self.take()[1]
            value, terms = self.nested(self.unary)
            return (-value if sign == "-" else value), terms
        return self.power()

    def power(self):
        base, terms = self.atom()
        if self.peek() == ("op", "^"):
            self.take()
            exponent, _ = self.nested(self.unary)
            if not exponent.is_Integer:
                raise ModelError(f"{self.where}: only integer powers are allowed in {self.text!r}")
            if abs(exponent) > MAX_EXPONENT:
                raise ModelError(f"{self.where}: power {exponent} beyond the grammar's limit |n| <= {MAX_EXPONENT} "
                                 f"in {self.text!r}")
            if base == 0 and exponent < 0:
                raise ModelError(f"{self.where}: division by zero in {self.text!r}")
            return self.checked(base ** exponent, terms ** int(abs(exponent)))
        return base, terms

    def atom(self):
        kind, value = self.take()
        if kind == "num":
            return self.checked(_literal(value, self.where), 1)
        if kind == "name":
            return self.name(value), 1
        if value == "(":
            inner = self.nested(self.sum)
            if self.take() != ("op", ")"):
                raise ModelError(f"{self.where}: missing ')' in {self.text!r}")
            return inner
        raise ModelError(f"{self.where}: unexpected {value!r} in {self.text!r}")

    def name(self, name: str):
        if name == "pi":
            return sp.pi
        if name == "q":
            if self.joint_variable is None:
                raise ModelError(f"{self.where}: the joint variable q may only appear in the joint's DH slot")
            return self.joint_variable
        return self.names(name, self.where)


def _literal(text: str, where: str) -> sp.Rational:
    # the exponent is looked at before Fraction builds 10**exponent (1e999999999 would never return)
    mantissa, _, exponent = text.lower().partition("e")
    if exponent and abs(int(exponent)) > 400:
        raise ModelError(f"{where}: the number {text} is out of range (every number is 0 or within [1e-30, 1e30])")
    return exact(text)


def check_magnitude(value, where, text) -> None:
    # every number of the value, alone or as a coefficient: 0 or within [1e-30, 1e30]
    for number in ({value} if value.is_Rational else value.atoms(sp.Rational)):
        p, q = abs(number.p), number.q
        if p and (p > MAX_MAGNITUDE * q or p * MAX_MAGNITUDE < q):
            shown = f"{float(number):.3g}" if p < 10 ** 300 * q else "beyond 1e300"
            raise ModelError(f"{where}: the number {shown} in {text!r} is out of range (every number, written or "
                             f"computed, is 0 or within [1e-30, 1e30])")


def exact(text) -> sp.Rational:
    fraction = Fraction(str(text))
    return sp.Rational(fraction.numerator, fraction.denominator)
