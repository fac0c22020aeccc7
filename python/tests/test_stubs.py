"""The type stubs (clamp/_clamp.pyi) describe the native module as it is: every public name has a
stub and every stub names something real; every function's and method's parameters have the
stub's names, order, kinds and defaults. General over the module, so that it holds for every
binding file's section.

Defaults that pyo3 shows as `...` (written as Rust expressions, the library's `Default`s) cannot
be read from the module; for the functions named as a `clamp` command they are compared with
that command's `--help` ("[default: X]" of the flag with the parameter's name)."""

import ast
import inspect
import re
import subprocess
import types
from functools import lru_cache
from pathlib import Path

import pytest

import clamp._clamp as native

STUB = Path(native.__file__).with_name("_clamp.pyi")
TREE = ast.parse(STUB.read_text(), filename=str(STUB))


def _public(names):
    return {n for n in names if not n.startswith("_")}


def _stub_top():
    """Top-level stubs by name: functions, classes and annotated names (constants). Plain
    assignments are the stub's own type aliases (Path, Array, Demos, ...)."""
    out, aliases = {}, set()
    for node in TREE.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = node
        elif isinstance(node, ast.Assign):
            aliases.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return out, aliases


STUBS, ALIASES = _stub_top()
CLASSES = sorted(n for n, node in STUBS.items() if isinstance(node, ast.ClassDef))
FUNCTIONS = sorted(n for n, node in STUBS.items() if isinstance(node, ast.FunctionDef))


def _decorators(fn):
    return {d.id for d in fn.decorator_list if isinstance(d, ast.Name)}


def _class_members(cls_node):
    members = {}
    for node in cls_node.body:
        if isinstance(node, ast.FunctionDef):
            members[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            members[node.target.id] = node
    return members


def test_every_public_name_has_a_stub_and_every_stub_is_real():
    real = _public(dir(native)) | {"__version__"}
    missing = sorted(real - set(STUBS))
    assert not missing, f"no stub in {STUB.name} for {missing}"
    unreal = sorted(set(STUBS) - real - set(dir(native)))
    assert not unreal, f"stubs of names clamp._clamp does not have: {unreal}"
    shadowing = sorted(ALIASES & set(dir(native)))
    assert not shadowing, f"stub aliases that hide real names: {shadowing}"


def test_kinds_of_names():
    for name, node in STUBS.items():
        obj = getattr(native, name)
        if isinstance(node, ast.ClassDef):
            assert isinstance(obj, type), f"{name} is stubbed as a class"
        elif isinstance(node, ast.FunctionDef):
            assert callable(obj) and not isinstance(obj, type), f"{name} is stubbed as a function"
        else:
            assert not callable(obj), f"{name} is stubbed as a constant"


@pytest.mark.parametrize("name", CLASSES)
def test_class_members(name):
    cls = getattr(native, name)
    stubs = _class_members(STUBS[name])
    real = _public(cls.__dict__)
    missing = sorted(real - set(stubs))
    assert not missing, f"{name}: no stub for {missing}"
    for member, node in stubs.items():
        if member == "__init__":
            assert cls.__text_signature__ is not None, f"{name} has no constructor"
            continue
        assert hasattr(cls, member), f"{name}.{member} is stubbed but does not exist"
        raw = inspect.getattr_static(cls, member)
        if isinstance(node, ast.AnnAssign):
            continue
        decorators = _decorators(node)
        if "property" in decorators:
            assert isinstance(raw, (types.GetSetDescriptorType, property)), (
                f"{name}.{member} is stubbed as a property"
            )
        elif "staticmethod" in decorators:
            assert isinstance(raw, staticmethod), f"{name}.{member} is stubbed as a staticmethod"
        elif "classmethod" in decorators:
            assert isinstance(raw, (classmethod, types.ClassMethodDescriptorType)), (
                f"{name}.{member} is stubbed as a classmethod"
            )
        else:
            assert not isinstance(raw, (staticmethod, classmethod, types.GetSetDescriptorType)), (
                f"{name}.{member} is stubbed as a method"
            )
    if cls.__text_signature__ is not None:
        assert "__init__" in stubs, f"{name} has a constructor; its stub has no __init__"


_KIND = {
    "posonly": inspect.Parameter.POSITIONAL_ONLY,
    "args": inspect.Parameter.POSITIONAL_OR_KEYWORD,
    "vararg": inspect.Parameter.VAR_POSITIONAL,
    "kwonly": inspect.Parameter.KEYWORD_ONLY,
    "kwarg": inspect.Parameter.VAR_KEYWORD,
}

_NO_DEFAULT = object()


def _stub_parameters(fn):
    """(name, kind, default node or _NO_DEFAULT) of a stub's parameters, in order."""
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [_NO_DEFAULT] * (len(positional) - len(a.defaults)) + list(a.defaults)
    out = []
    for i, arg in enumerate(positional):
        kind = "posonly" if i < len(a.posonlyargs) else "args"
        out.append((arg.arg, _KIND[kind], defaults[i]))
    if a.vararg:
        out.append((a.vararg.arg, _KIND["vararg"], _NO_DEFAULT))
    for arg, default in zip(a.kwonlyargs, a.kw_defaults):
        out.append((arg.arg, _KIND["kwonly"], _NO_DEFAULT if default is None else default))
    if a.kwarg:
        out.append((a.kwarg.arg, _KIND["kwarg"], _NO_DEFAULT))
    return out


def _callables():
    """(label, real callable's signature, stub FunctionDef, drop the first parameter, the CLI
    command it is) for every stubbed function, constructor and method."""
    out = []
    for name in FUNCTIONS:
        out.append((name, lambda n=name: inspect.signature(getattr(native, n)), STUBS[name], False, name))
    for cname in CLASSES:
        cls = getattr(native, cname)
        for member, node in _class_members(STUBS[cname]).items():
            if not isinstance(node, ast.FunctionDef) or "property" in _decorators(node):
                continue
            label = f"{cname}.{member}"
            if member == "__init__":
                out.append((label, lambda c=cls: inspect.signature(c), node, True, None))
                continue
            if not hasattr(cls, member) or isinstance(
                inspect.getattr_static(cls, member), types.GetSetDescriptorType
            ):
                continue  # test_class_members says so
            static = "staticmethod" in _decorators(node)
            out.append(
                (label, lambda c=cls, m=member: inspect.signature(getattr(c, m)), node, not static, None)
            )
    return out


CALLABLES = _callables()


@lru_cache(maxsize=None)
def _cli_defaults(command):
    """{flag: default text} of `clamp COMMAND -h`, or None when there is no such command."""
    from conftest import cli_path

    result = subprocess.run([str(cli_path()), command, "-h"], capture_output=True, text=True)
    if result.returncode != 0:
        return None
    defaults = {}
    for line in result.stdout.splitlines():
        m = re.match(r"\s+(?:-\w, )?--([\w-]+)(?: <[^>]+>)?\s+.*?\[default: ([^\]]+)\]", line)
        if m:
            defaults[m.group(1)] = m.group(2)
    return defaults


def _same_default(stub_value, cli_text):
    if isinstance(stub_value, bool):
        # A flag's true/false, or an on|off flag (`--joint-limits on`) taken as a bool.
        return cli_text in ((str(stub_value).lower(),) + (("on",) if stub_value else ("off",)))
    if isinstance(stub_value, (int, float)):
        try:
            return float(cli_text) == stub_value
        except ValueError:
            return False
    return str(stub_value) == cli_text


@pytest.mark.parametrize(
    "label, real_signature, node, drop_first, command", CALLABLES, ids=[c[0] for c in CALLABLES]
)
def test_signature(label, real_signature, node, drop_first, command):
    try:
        real = list(real_signature().parameters.values())
    except ValueError:
        pytest.fail(f"{label}: the module gives no signature (a missing text signature?)")
    stub = _stub_parameters(node)
    if drop_first:
        assert stub and stub[0][0] == "self", f"{label}: the stub's first parameter is not self"
        stub = stub[1:]
        # A method's self is positional-only in the real signature; it is not compared.
        if real and real[0].name in ("self", "$self"):
            real = real[1:]
    assert [(p.name, p.kind) for p in real] == [(n, k) for n, k, _ in stub], (
        f"{label}: parameters (name, kind) differ between the module and the stub"
    )
    cli = _cli_defaults(command) if command else None
    for p, (name, _, default) in zip(real, stub):
        has_real = p.default is not inspect.Parameter.empty
        assert has_real == (default is not _NO_DEFAULT), (
            f"{label}: {name} has a default in one and not the other"
        )
        if not has_real:
            continue
        try:
            value = ast.literal_eval(default)
        except ValueError:
            pytest.fail(f"{label}: {name}'s stub default is not a literal: {ast.unparse(default)}")
        if p.default is not Ellipsis:
            assert (type(value), value) == (type(p.default), p.default), (
                f"{label}: {name} defaults to {p.default!r}, the stub says {value!r}"
            )
        elif cli is not None:
            flag = name.rstrip("_").replace("_", "-")
            if flag in cli:
                assert _same_default(value, cli[flag]), (
                    f"{label}: {name}'s stub default {value!r} is not `clamp {command} --{flag}`'s "
                    f"{cli[flag]!r}"
                )


def test_cli_defaults_are_read():
    """The --help parser finds the defaults it compares (a parser that found nothing would
    pass every comparison above)."""
    learn = _cli_defaults("learn")
    assert learn["align"] == "dtw" and learn["coupling"] == "per-axis"
    assert float(learn["lambda"]) == 1e-10
    assert _cli_defaults("no-such-command") is None
