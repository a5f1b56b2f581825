"""Python signatures for the compiled jobs. Their settings are keyword arguments read from one
table (python/src/settings.hpp) and listed in the docstring's first line,
`solve(scenario, *, progress=None, solver=None, ...)`; pybind11 gives such a function no
signature, so each job is wrapped in a Python function whose __signature__ is that line:
inspect.signature, help() and IDEs then see every keyword and its default."""

import ast
import functools
import inspect


def signature_from_doc(function):
    """The inspect.Signature written as the first line of `function`'s docstring."""
    first = (function.__doc__ or "").splitlines()[0]
    name, _, rest = first.partition("(")
    if name != function.__name__ or not rest.endswith(")"):
        raise ValueError(f"{function.__name__}: the docstring does not open with its signature: {first!r}")
    args = ast.parse(f"def f({rest[:-1]}): pass").body[0].args
    P = inspect.Parameter
    positional = [(a, P.POSITIONAL_ONLY) for a in args.posonlyargs] + [(a, P.POSITIONAL_OR_KEYWORD) for a in args.args]
    defaults = [P.empty] * (len(positional) - len(args.defaults)) + [ast.literal_eval(d) for d in args.defaults]
    parameters = [P(a.arg, kind, default=d) for (a, kind), d in zip(positional, defaults)]
    parameters += [P(a.arg, P.KEYWORD_ONLY, default=P.empty if d is None else ast.literal_eval(d))
                   for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    return inspect.Signature(parameters)


def with_signature(function):
    """`function` (a compiled job) behind a Python function with its documented signature."""
    signature = signature_from_doc(function)

    @functools.wraps(function)
    def job(*args, **kwargs):
        return function(*args, **kwargs)

    job.__signature__ = signature
    job.__module__ = "smg"
    return job
