"""The package's type stub (``hexapod/__init__.pyi``) against the module itself: every public
name is in the stub, every stubbed function and method takes the parameters the module's own
signature has (names, order and kinds), and every public function, class and method of the
module has a docstring."""

import ast
import inspect
import pathlib

import pytest

import hexapod


def stub_tree():
    stub = pathlib.Path(hexapod.__file__).with_name("__init__.pyi")
    if not stub.is_file():
        stub = pathlib.Path(__file__).parents[2] / "crates/hexapod-py/python/hexapod/__init__.pyi"
    return ast.parse(stub.read_text())


def public_names():
    return {name for name in hexapod.__all__ if not name.startswith("__")}


def stub_parameters(node: ast.FunctionDef, method: bool):
    """The stub's parameters of `node` as (name, kind), `self` or `cls` left out."""
    args = node.args
    params = [(a.arg, "positional") for a in args.posonlyargs + args.args]
    if method and params and params[0][0] in ("self", "cls"):
        params = params[1:]
    if args.vararg:
        params.append((args.vararg.arg, "var"))
    params += [(a.arg, "keyword") for a in args.kwonlyargs]
    if args.kwarg:
        params.append((args.kwarg.arg, "var"))
    return params


def module_parameters(obj):
    """The module's own parameters of `obj` as (name, kind), or None where Python has no
    signature for it."""
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    kinds = {
        inspect.Parameter.POSITIONAL_ONLY: "positional",
        inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional",
        inspect.Parameter.VAR_POSITIONAL: "var",
        inspect.Parameter.KEYWORD_ONLY: "keyword",
        inspect.Parameter.VAR_KEYWORD: "var",
    }
    return [(p.name, kinds[p.kind]) for p in signature.parameters.values()
            if p.name not in ("self", "cls")]


def stubbed_callables():
    """(qualified name, stub node, module object, is a method) of every stubbed function and
    method of a public name."""
    found = []
    public = public_names()
    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef) and node.name in public:
            found.append((node.name, node, getattr(hexapod, node.name), False))
        if isinstance(node, ast.ClassDef) and node.name in public:
            cls = getattr(hexapod, node.name)
            for item in node.body:
                if not isinstance(item, ast.FunctionDef):
                    continue
                decorators = {getattr(d, "id", getattr(d, "attr", "")) for d in item.decorator_list}
                if "property" in decorators or "overload" in decorators:
                    continue
                if item.name.startswith("__") and item.name != "__init__":
                    continue
                real = cls if item.name == "__init__" else getattr(cls, item.name, None)
                found.append((f"{node.name}.{item.name}", item, real, True))
    return found


def test_the_stub_names_what_the_module_has():
    tree = stub_tree()
    top = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    top |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    public = public_names()
    assert public <= top, public - top
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in public:
            cls = getattr(hexapod, node.name)
            stubbed = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            stubbed |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
            real = {name for name in vars(cls) if not name.startswith("_")}
            assert real <= stubbed | {"mro"}, (node.name, real - stubbed)


@pytest.mark.parametrize("name, node, real, method", stubbed_callables(),
                         ids=lambda v: v if isinstance(v, str) else "")
def test_each_stubbed_signature_is_the_module_s(name, node, real, method):
    assert real is not None, f"{name} is stubbed but the module has no such attribute"
    own = module_parameters(real)
    assert own is not None, f"{name}: the module gives Python no signature (text_signature)"
    stubbed = stub_parameters(node, method)
    if own and own[-1][1] == "var" and (not stubbed or stubbed[-1] != own[-1]):
        # The module takes `**config`: the stub spells those keywords out, keyword-only,
        # after the module's own named parameters.
        named = own[:-1]
        assert stubbed[:len(named)] == named, name
        assert all(kind == "keyword" for _, kind in stubbed[len(named):]), name
    else:
        assert stubbed == own, name


def test_the_signature_check_finds_a_wrong_stub():
    wrong = ast.parse("def rollout(config, robot, *, extra): ...").body[0]
    assert stub_parameters(wrong, False) != module_parameters(hexapod.rollout)


def test_every_public_function_class_and_method_has_a_docstring():
    missing = []
    for name in sorted(public_names()):
        obj = getattr(hexapod, name)
        if not (inspect.isclass(obj) or callable(obj)):
            continue
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for attr, value in vars(obj).items():
                if attr.startswith("_") or not callable(value):
                    continue
                if not (getattr(value, "__doc__", None) or "").strip():
                    missing.append(f"{name}.{attr}")
    assert not missing, missing
