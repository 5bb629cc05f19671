"""The public surface: `__all__`, and the `.pyi` stub of the native module against the module
itself (a small stubtest: every name, member and parameter list must agree)."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path
from typing import Any

import pytest

import guidebot
import guidebot._guidebot as native

STUB = Path(native.__file__).with_name("_guidebot.pyi")


def test_all_names_exist_and_are_curated() -> None:
    assert len(set(guidebot.__all__)) == len(guidebot.__all__)
    for name in guidebot.__all__:
        assert hasattr(guidebot, name), name
    public = {n for n in vars(guidebot) if not n.startswith("_")}
    modules = {n for n in public if inspect.ismodule(getattr(guidebot, n))}
    assert public - modules <= set(guidebot.__all__), "public names missing from __all__"


def test_package_ships_stub_and_py_typed() -> None:
    here = Path(guidebot.__file__).parent
    assert STUB.is_file()
    assert (here / "py.typed").is_file()


def test_native_module_is_private_and_classes_claim_the_package() -> None:
    assert native.__name__ == "guidebot._guidebot"
    for name in ("Scenario", "Simulation", "Navigator", "Config", "SensorFrame", "Metrics"):
        assert getattr(guidebot, name).__module__ == "guidebot"


def _stub() -> ast.Module:
    return ast.parse(STUB.read_text(), filename=str(STUB))


def _is_alias(node: ast.stmt) -> bool:
    """A stub-only type alias (`_Point = tuple[float, float]`)."""
    return isinstance(node, ast.Assign) and all(
        isinstance(t, ast.Name) and t.id.startswith("_") and not t.id.startswith("__") for t in node.targets
    )


def _stub_names(module: ast.Module) -> set[str]:
    names = set()
    for node in module.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign) and not _is_alias(node):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def test_stub_declares_exactly_the_module() -> None:
    stub = _stub_names(_stub())
    runtime = {n for n in dir(native) if not n.startswith("__")} | {"__all__", "__version__"}
    assert stub == runtime


def test_stub_all_is_the_modules() -> None:
    [value] = [
        node.value
        for node in _stub().body
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets)
    ]
    assert sorted(ast.literal_eval(value)) == sorted(native.__all__)


def _params(args: ast.arguments) -> list[tuple[str, str]]:
    """(name, kind) of each parameter, `self`/`cls` left out."""
    out = [(a.arg, "POSITIONAL_ONLY") for a in args.posonlyargs]
    out += [(a.arg, "POSITIONAL_OR_KEYWORD") for a in args.args]
    if args.vararg:
        out.append((args.vararg.arg, "VAR_POSITIONAL"))
    out += [(a.arg, "KEYWORD_ONLY") for a in args.kwonlyargs]
    if args.kwarg:
        out.append((args.kwarg.arg, "VAR_KEYWORD"))
    return [(n, k) for n, k in out if n not in ("self", "cls")]


def _runtime_params(obj: Any) -> list[tuple[str, str]] | None:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    # pyo3 marks `self` positional-only; the stub does not need to.
    return [
        (p.name, "POSITIONAL_OR_KEYWORD" if p.kind is p.POSITIONAL_ONLY else p.kind.name)
        for p in sig.parameters.values()
        if p.name not in ("self", "cls")
    ]


def _compare(stub_args: ast.arguments, obj: Any, where: str) -> None:
    runtime = _runtime_params(obj)
    if runtime is None:  # a slot wrapper (`__repr__`) or a builtin without a signature
        return
    stub = [(n, "POSITIONAL_OR_KEYWORD" if k == "POSITIONAL_ONLY" else k) for n, k in _params(stub_args)]
    assert stub == runtime, where


def test_stub_functions_match_runtime_signatures() -> None:
    for node in _stub().body:
        if isinstance(node, ast.FunctionDef):
            _compare(node.args, getattr(native, node.name), node.name)


@pytest.mark.parametrize(
    "node",
    [n for n in _stub().body if isinstance(n, ast.ClassDef)],
    ids=lambda n: n.name,
)
def test_stub_classes_match_runtime_members(node: ast.ClassDef) -> None:
    cls = getattr(native, node.name)
    assert isinstance(cls, type)
    stub_members: dict[str, ast.AST] = {}
    for item in node.body:
        if isinstance(item, ast.FunctionDef):
            stub_members.setdefault(item.name, item)
        elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
            stub_members[item.target.id] = item
    if issubclass(cls, BaseException):
        # Exceptions carry attributes set on each instance, not class members.
        assert set(stub_members) <= {"origin", "problems", "field"}
        return
    runtime_public = {n for n in vars(cls) if not n.startswith("_")}
    stub_public = {n for n in stub_members if not n.startswith("_")}
    assert stub_public == runtime_public, node.name
    for name, item in stub_members.items():
        if name == "__new__":
            assert isinstance(item, ast.FunctionDef)
            _compare(item.args, cls, f"{node.name}()")
            continue
        if name == "__getattr__":
            # pyo3 implements it in the `__getattribute__` slot (falling back to it).
            assert "__getattribute__" in vars(cls), node.name
            continue
        assert hasattr(cls, name), f"{node.name}.{name}"
        attr = inspect.getattr_static(cls, name)
        if isinstance(item, ast.FunctionDef):
            decorators = {d.id if isinstance(d, ast.Name) else getattr(d, "attr", "") for d in item.decorator_list}
            if "property" in decorators or "setter" in decorators:
                assert inspect.isdatadescriptor(attr), f"{node.name}.{name} is not a property"
            elif "staticmethod" in decorators:
                assert isinstance(attr, staticmethod), f"{node.name}.{name} is not a staticmethod"
                _compare(item.args, getattr(cls, name), f"{node.name}.{name}")
            else:
                assert callable(attr) and not inspect.isdatadescriptor(attr), f"{node.name}.{name}"
                _compare(item.args, attr, f"{node.name}.{name}")


def test_constants() -> None:
    assert guidebot.MAX_RANGE_SENSORS == 24
    assert guidebot.MAX_WAYPOINTS == 64
    assert guidebot.BEHAVIORS[0] == "go-to-goal" and "follow-wall-left" in guidebot.BEHAVIORS
    assert len(guidebot.BEHAVIORS) == 9
    bits = list(guidebot.EVENTS.values())
    assert len(set(bits)) == len(bits) and all(b & (b - 1) == 0 for b in bits)
    assert guidebot.EVENTS["at-goal"] == 1 and "calibrating" in guidebot.EVENTS


def test_value_types_unpack_compare_and_hash() -> None:
    p = guidebot.Pose(1.0, 2.0, 0.5)
    x, y, heading = p
    assert (x, y, heading) == (1.0, 2.0, 0.5)
    assert p == guidebot.Pose(1.0, 2.0, 0.5) and p != guidebot.Pose(1.0, 2.0, 0.25)
    assert hash(p) == hash(guidebot.Pose(1.0, 2.0, 0.5))
    assert hash(guidebot.Pose(0.0)) == hash(guidebot.Pose(-0.0))
    w = guidebot.WheelSpeeds(3.0, -3.0)
    assert tuple(w) == (3.0, -3.0) and len(w) == 2
    assert repr(w) == "WheelSpeeds(left=3.0, right=-3.0)"
    with pytest.raises(AttributeError):
        p.x = 3.0  # type: ignore[misc]


def test_importing_guidebot_needs_none_of_the_extras() -> None:
    import subprocess
    import sys

    code = (
        "import sys, guidebot\n"
        "extras = {'matplotlib', 'gymnasium', 'pandas', 'mcap'} & set(sys.modules)\n"
        "assert not extras, extras\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
