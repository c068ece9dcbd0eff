"""The compiler: one pass from nodes to closures, its operators' meaning read from the table.

An expression is compiled once into nested closures (guards run at every 50 ms control sample
of thousands of runs, so the tree is never re-walked per call), for one of two backends:

- ``"scalar"`` (:func:`compile_scalar`, :func:`evaluate`): env of floats and bools -> float
  or bool, with each row's ``scalar`` implementation (``and``/``or`` short-circuit);
- ``"vector"`` (:func:`compile_vector`): env of numpy arrays (a whole trace) -> array, with
  each row's ``vector`` implementation.

A flat chain (:class:`~hybridverify.automata.expr.nodes.Series`, ``a + b - c ...``) compiles
to one loop, left to right, so neither compiling nor calling it recurses along the chain.  A
failing evaluation raises :class:`EvaluationError`, an InputError that names the file and
place the expression was parsed from and the time of the sample (docs/automata-format.md,
"Expressions").

:func:`compile_robustness` / :func:`robustness` give the quantitative semantics of signal
temporal logic for a condition, from each row's ``robustness``: ``a < b`` and ``a <= b`` give
``b - a``; ``a > b`` and ``a >= b`` give ``a - b``; ``a == b`` gives ``-|a - b|`` and
``a != b`` gives ``|a - b|``; ``and`` is min, ``or`` is max, ``not`` is negation.  A boolean
atom (``true``, ``false``, a boolean quantity) has no distance of its own: it gets
``+BOOL_ROBUSTNESS`` (1.0) when true and ``-BOOL_ROBUSTNESS`` when false, never infinity,
*unless* a robustness alias gives it a numeric companion (``{"in_safety_zone": "5.0 -
dist_rov"}``), in which case the alias value is used, clipped to the side the boolean is on,
so the sign always agrees with the boolean.  A unit-less +-1 caps the margin of a conjunction
that contains it, so declare aliases for every boolean quantity whose margin matters.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Mapping
from functools import reduce
from typing import Any

import numpy as np

from hybridverify.automata.expr.nodes import Bool, Compare, Name, Node, Num, Series, source_of
from hybridverify.automata.expr.operators import (
    BOOL_ROBUSTNESS, CONNECTIVE_FORM, FUNCTION_FORM, IDENTITY, PREFIX_FORM,
)
from hybridverify.automata.expr.parser import shortened
from hybridverify.errors import InputError

__all__ = ["EvaluationError", "compile_scalar", "compile_vector", "compile_robustness",
           "evaluate", "robustness"]

Env = Mapping[str, Any]
Fn = Callable[[Env], Any]
SCALAR, VECTOR = "scalar", "vector"


class EvaluationError(InputError, ValueError):
    """An expression could not be evaluated (division by zero, sqrt of a negative, no value).

    A defect of the input model, so an :class:`~hybridverify.errors.InputError` (one line,
    exit 2 in the CLI) naming the file and place the expression was parsed from, when known,
    and the time of the sample; still a ValueError for the callers that catch that.
    """


#: The hint of an evaluation that fails on the values of a run.
_DOMAIN_HINT = ("the expression must be defined in every state a run reaches: no division by "
                "zero, no square root of a negative number, no overflow")


#: Closures with the operator inlined, for the prefix operators of every other guard: an
#: implementation found here compiles to its own bytecode, not to a call (same value).
_INLINE_PREFIX: dict[Callable[[Any], Any], Callable[[Fn], Fn]] = {
    operator.not_: lambda f: (lambda env: not f(env)),
    operator.neg: lambda f: (lambda env: -f(env)),
}


def _compile(node: Node, backend: str) -> Fn:
    # Recursive, one frame per level of a tree the parser accepted (MAX_DEPTH).
    if isinstance(node, (Num, Bool)):
        value = node.value
        if backend == SCALAR:
            value = float(value) if isinstance(node, Num) else bool(value)
        return lambda env: value
    if isinstance(node, Name):
        name = node.id
        return lambda env: env[name]
    if isinstance(node, Compare):
        fs = [_compile(operand, backend) for operand in node.operands]
        return _chain([getattr(row, backend) for row in node.rows], fs, backend)
    if isinstance(node, Series):
        return _series([getattr(row, backend) for row in node.rows],
                       [_compile(operand, backend) for operand in node.operands])
    row = getattr(node, "row", None)
    if row is None:
        raise TypeError(f"cannot compile node {node!r}")
    impl = getattr(row, backend)
    fs = [_compile(child, backend) for child in node.children()]
    if row.form == PREFIX_FORM:
        f = fs[0]
        if impl is IDENTITY:
            return f
        inline = _INLINE_PREFIX.get(impl)
        return inline(f) if inline is not None else (lambda env: impl(f(env)))
    if row.form == CONNECTIVE_FORM:
        if backend == SCALAR:
            return impl(fs)  # builds a short-circuiting closure
        return lambda env: reduce(impl, [f(env) for f in fs])
    if len(fs) == 1 and row.form == FUNCTION_FORM:
        f = fs[0]
        return lambda env: impl(f(env))
    if len(fs) == 2:
        a, b = fs
        return lambda env: impl(a(env), b(env))
    return lambda env: impl(*[f(env) for f in fs])


def _series(ops: list[Callable[[Any, Any], Any]], fs: list[Fn]) -> Fn:
    # a + b - c ...: left to right in a loop, the value ((a + b) - c) of the nested form.
    first, steps = fs[0], tuple(zip(ops, fs[1:]))
    if len(steps) == 2:
        (op1, b), (op2, c) = steps
        return lambda env: op2(op1(first(env), b(env)), c(env))

    def series(env: Env) -> Any:
        value = first(env)
        for op, f in steps:
            value = op(value, f(env))
        return value
    return series


def _chain(ops: list[Callable[[Any, Any], Any]], fs: list[Fn], backend: str) -> Fn:
    if backend == VECTOR:
        def chain_all(env: Env) -> Any:
            vals = [f(env) for f in fs]
            out = ops[0](vals[0], vals[1])
            for i in range(1, len(ops)):
                out = np.logical_and(out, ops[i](vals[i], vals[i + 1]))
            return out
        return chain_all
    if len(ops) == 1:
        op, a, b = ops[0], fs[0], fs[1]
        return lambda env: op(a(env), b(env))

    def chain(env: Env) -> bool:
        left = fs[0](env)
        for op_, f_ in zip(ops, fs[1:]):
            right = f_(env)
            if not op_(left, right):
                return False
            left = right
        return True
    return chain


def _guarded(fn: Fn, node: Node) -> Fn:
    # The closure that runs: errors become one EvaluationError naming where `node` was written
    # (looked up once, here) and the time of the sample (env["t"], when a number).
    source = source_of(node)
    file, location = (source.file, source.location) if source is not None else (None, None)
    hint = _DOMAIN_HINT if source is not None else None

    def failure(head: str, detail: str | None, env: Env) -> EvaluationError:
        t = env.get("t") if isinstance(env, Mapping) else None
        if isinstance(t, (int, float, np.floating)) and not isinstance(t, bool):
            head += f" at t = {t:.9g} s"
        message = f"{head}: {detail}" if detail else head
        return EvaluationError(message, file=file, location=location,
                               hint=hint if detail else None)

    def run(env: Env) -> Any:
        try:
            return fn(env)
        except KeyError as exc:
            raise failure(f"no value for `{exc.args[0]}` in `{shortened(str(node))}`", None,
                          env) from None
        except (ZeroDivisionError, ValueError, OverflowError, TypeError) as exc:
            raise failure(f"cannot evaluate `{shortened(str(node))}`", str(exc), env) from None
    return run


def compile_scalar(node: Node) -> Fn:
    """Compile once into a closure ``env -> float | bool`` (env: name -> float/bool).

    Raises :class:`EvaluationError` at call time for a missing name, a division by zero, the
    square root of a negative number, and the like, naming where ``node`` was parsed from
    (:func:`~hybridverify.automata.expr.parse` with ``file``/``location``) and ``env["t"]``.
    """
    return _guarded(_compile(node, SCALAR), node)


def compile_vector(node: Node) -> Fn:
    """Compile once into ``env -> array``, env mapping names to numpy arrays (or scalars)."""
    return _guarded(_compile(node, VECTOR), node)


_CACHE: dict[int, tuple[Node, Fn]] = {}


def evaluate(node: Node, env: Env) -> float | bool:
    """Value of ``node`` in ``env``; the compiled closure is cached for the node object."""
    hit = _CACHE.get(id(node))
    if hit is None or hit[0] is not node:
        if len(_CACHE) > 4096:
            _CACHE.clear()
        hit = (node, compile_scalar(node))
        _CACHE[id(node)] = hit
    value = hit[1](env)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    return float(value)


# ------------------------------------------------------------------------------ robustness

def _is_bool(v: Any) -> bool:
    return isinstance(v, (bool, np.bool_)) or (isinstance(v, np.ndarray) and v.dtype == bool)


def _sign_rob(v: Any) -> Any:
    return np.where(np.asarray(v, dtype=bool), BOOL_ROBUSTNESS, -BOOL_ROBUSTNESS)


def _robust(node: Node, aliases: Mapping[str, Node]) -> Fn:
    # Recursive like _compile; numeric sub-expressions are compiled with the vector backend.
    if isinstance(node, Bool):
        r = BOOL_ROBUSTNESS if node.value else -BOOL_ROBUSTNESS
        return lambda env: r
    if isinstance(node, Name):
        return _robust_name(node.id, aliases)
    if isinstance(node, Compare):
        return _robust_chain(node)
    row = getattr(node, "row", None)
    if row is None or row.robustness is None:
        raise TypeError(f"`{node}` is a number where a condition is expected")
    rob = row.robustness
    fs = [_robust(child, aliases) for child in node.children()]
    if row.form == PREFIX_FORM:
        f = fs[0]
        return lambda env: rob(f(env))
    return lambda env: reduce(rob, [f(env) for f in fs])


def _robust_name(name: str, aliases: Mapping[str, Node]) -> Fn:
    if name in aliases:
        companion = _compile(aliases[name], VECTOR)

        def aliased(env: Env) -> Any:
            v = np.asarray(env[name], dtype=bool)
            c = np.asarray(companion(env), dtype=float)
            return np.where(v, np.maximum(c, 0.0), np.minimum(c, 0.0))
        return aliased

    def plain(env: Env) -> Any:
        v = env[name]
        if not _is_bool(v):
            raise TypeError(f"`{name}` is a number where a condition is expected")
        return _sign_rob(v)
    return plain


def _robust_chain(node: Compare) -> Fn:
    fs = [_compile(o, VECTOR) for o in node.operands]
    rows = node.rows

    def compare(env: Env) -> Any:
        vals = [f(env) for f in fs]
        out = None
        for i, row in enumerate(rows):
            a, b = vals[i], vals[i + 1]
            if _is_bool(a) or _is_bool(b):
                r = _sign_rob(row.vector(a, b))
            else:
                r = row.robustness(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
            out = r if out is None else np.minimum(out, r)
        return out
    return compare


def compile_robustness(node: Node, aliases: Mapping[str, Node] | None = None) -> Fn:
    """Compile a condition into ``env -> robustness`` (STL quantitative semantics).

    Positive when the condition holds, negative when it does not (zero on the boundary); see
    the module docstring for each operator.  ``aliases`` maps boolean quantity names to
    numeric expressions that are positive exactly where the boolean is true.  Works on
    scalars and on numpy arrays alike.
    """
    return _guarded(_robust(node, dict(aliases or {})), node)


def robustness(node: Node, env: Env, aliases: Mapping[str, Node] | None = None) -> float:
    """Robustness of the condition ``node`` in one environment of scalars."""
    return float(compile_robustness(node, aliases)(env))
