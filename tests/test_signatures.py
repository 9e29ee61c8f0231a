"""How many parameters a function of skyroute takes (issue 21: options travel as objects, kernels take bundles).

An AST scan of ``src/skyroute``. A parameter is every name in a signature
(positional, keyword-only, ``*args``, ``**kwargs``), less the ``self`` or
``cls`` of a method. The limits:

- `LIMIT` for every function, except
- the Numba kernels (decorated with ``njit``/``jit``, or in a kernel module):
  `KERNEL_LIMIT`; past it their arrays go in bundles (tuples the kernel
  unpacks, as ``search._labels.run`` takes its label pool);
- the public entry points of `ENTRY_POINTS`: `ENTRY_LIMIT`, with the
  ``rules`` object and the flat keywords named as its fields counted as one,
  and the same for ``bounds`` (the flat keywords are a convenience on top);
- the faces: the command-line commands, whose parameters are their options
  (Typer reads each option off the signature), found on the Typer app.

What exceeds its limit is listed in `KERNEL_EXCEPTIONS` with a reason, or
waits in `PENDING`.
"""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from skyroute.learn import Kriging
from skyroute.rules import Bounds, FlightRules

SRC = Path(__file__).resolve().parents[1] / "src" / "skyroute"

LIMIT = 10
KERNEL_LIMIT = 14
ENTRY_LIMIT = 12

#: The modules that hold Numba kernels and their inline helpers.
KERNEL_MODULES = frozenset({"_kernel", "_queue", "_labels", "_grid", "_volume", "_volume_front", "_fast"})
_JIT_DECORATORS = frozenset({"njit", "jit", "vectorize", "guvectorize", "stencil"})

#: The public entry points that may take up to `ENTRY_LIMIT` parameters (objects counted as one).
ENTRY_POINTS = frozenset(
    {
        "skyroute.planning.plan",
        "skyroute.planning.plan_many",
        "skyroute.tradeoffs.pareto",
        "skyroute.tradeoffs.constrained_plan",
        "skyroute.fields.distance_field",
        "skyroute.learn.learn",  # the learner's face: what to learn and how, as plan is the planner's
        "skyroute.learn.validate.validate",  # the validation's face: the scores, splits and baselines to run
    }
)

#: The objects whose fields may stand as flat keywords on an entry point, counted as one with the object.
OBJECTS = {
    "rules": frozenset(f.name for f in dataclasses.fields(FlightRules)),
    "bounds": frozenset(f.name for f in dataclasses.fields(Bounds)),
    "kriging": frozenset(f.name for f in dataclasses.fields(Kriging)),
}

#: Kernels allowed past `KERNEL_LIMIT`, each with the reason it stays there.
KERNEL_EXCEPTIONS: dict[str, str] = {}

# Functions past their limit until their modules take objects and bundles (issue 21); to be emptied.
PENDING: frozenset[str] = frozenset()


@dataclasses.dataclass(frozen=True)
class Signature:
    """One function of the scan: its qualified name, its parameters and what kind of function it is."""

    name: str
    params: tuple[str, ...]
    kernel: bool

    def count(self) -> int:
        """Parameters as the limits count them: on an entry point each object and its fields are one."""
        if self.name not in ENTRY_POINTS:
            return len(self.params)
        folded = set()
        for p in self.params:
            obj = next((o for o, fields in OBJECTS.items() if p == o or p in fields), None)
            folded.add(("object", obj) if obj else ("name", p))
        return len(folded)

    def limit(self) -> int:
        if self.kernel:
            return KERNEL_LIMIT
        return ENTRY_LIMIT if self.name in ENTRY_POINTS else LIMIT


def _decorator_name(node: ast.expr) -> str:
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    return node.id if isinstance(node, ast.Name) else ""


def signatures(source: str, module: str) -> list[Signature]:
    """Every function defined in `source` (module `module`), methods and nested functions included."""
    in_kernel_module = module.rsplit(".", 1)[-1] in KERNEL_MODULES
    found: list[Signature] = []

    def visit(node: ast.AST, prefix: str, in_class: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.", True)
            elif isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                a = child.args
                names = [x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs)]
                names += [f"*{a.vararg.arg}"] if a.vararg else []
                names += [f"**{a.kwarg.arg}"] if a.kwarg else []
                decorators = {_decorator_name(d) for d in child.decorator_list}
                if in_class and "staticmethod" not in decorators and names[:1] in (["self"], ["cls"]):
                    names = names[1:]
                kernel = in_kernel_module or bool(decorators & _JIT_DECORATORS)
                found.append(Signature(f"{prefix}{child.name}", tuple(names), kernel))
                visit(child, f"{prefix}{child.name}.", False)

    visit(ast.parse(source), f"{module}.", False)
    return found


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _all_signatures() -> list[Signature]:
    return [s for path in sorted(SRC.rglob("*.py")) for s in signatures(path.read_text(), _module_name(path))]


def _faces() -> set[str]:
    """The command-line commands, as registered on the Typer app and its groups."""
    import typer

    from skyroute.cli import app

    faces, apps = set(), [app]
    while apps:
        current = apps.pop()
        for command in current.registered_commands:
            callback = command.callback
            faces.add(f"{callback.__module__}.{callback.__qualname__}")
        apps += [
            group.typer_instance for group in current.registered_groups if isinstance(group.typer_instance, typer.Typer)
        ]
    return faces


def _violations() -> dict[str, Signature]:
    faces = _faces()
    return {s.name: s for s in _all_signatures() if s.name not in faces and s.count() > s.limit()}


def test_no_function_takes_more_parameters_than_its_limit():
    allowed = PENDING | set(KERNEL_EXCEPTIONS)
    over = {name: s for name, s in _violations().items() if name not in allowed}
    assert not over, "\n".join(
        f"{name}: {s.count()} parameters (limit {s.limit()}{', a kernel' if s.kernel else ''}): bundle them"
        for name, s in sorted(over.items())
    )


def test_the_allow_lists_name_only_functions_still_past_their_limits():
    # An entry that is fixed, renamed or gone leaves the lists, so that they only shrink.
    over = _violations()
    stale = sorted((PENDING | set(KERNEL_EXCEPTIONS)) - set(over))
    assert stale == []
    assert all(over[name].kernel for name in KERNEL_EXCEPTIONS)
    assert all(reason.strip() for reason in KERNEL_EXCEPTIONS.values())


def test_the_search_package_is_within_its_limits_without_exceptions():
    mine = [s for s in _all_signatures() if s.name.startswith("skyroute.search.")]
    assert len(mine) > 50  # the scan sees the package
    own = ("skyroute.search.volume.", "skyroute.search._volume.", "skyroute.search._volume_front.")
    over = [s.name for s in mine if s.count() > s.limit() and not s.name.startswith(own)]
    assert over == []


def test_the_faces_are_the_commands_of_the_command_line():
    faces = _faces()
    assert {"skyroute.cli._plan.plan_command", "skyroute.cli._pareto.pareto_command"} <= faces
    assert all(name.startswith("skyroute.cli.") for name in faces)
    known = {s.name for s in _all_signatures()}
    assert faces <= known  # each face is a function the scan sees, by the same name


@pytest.mark.parametrize(
    ("source", "name", "count", "limit"),
    [
        ("def f(a, b, c, d, e, f, g, h, i, j, k): pass", "m.f", 11, LIMIT),
        ("def f(a, /, b, *c, d, **e): pass", "m.f", 5, LIMIT),
        ("class C:\n    def f(self, a): pass\n    @classmethod\n    def g(cls, a): pass", "m.C.f", 1, LIMIT),
        ("class C:\n    @staticmethod\n    def f(self, a): pass", "m.C.f", 2, LIMIT),
        ("@njit(cache=True)\ndef f(a): pass", "m.f", 1, KERNEL_LIMIT),
        ("@numba.jit\ndef f(a): pass", "m.f", 1, KERNEL_LIMIT),
        ("def f():\n    def g(a, b): pass", "m.f.g", 2, LIMIT),
    ],
)
def test_the_scan_counts_parameters_and_tells_kernels(source, name, count, limit):
    found = {s.name: s for s in signatures(source, "m")}
    assert found[name].count() == count and found[name].limit() == limit


def test_an_entry_point_counts_an_object_and_its_flat_fields_as_one():
    flat = ", ".join(["qm", "source", "rules", "corner_cutting", "neighbours", "max_qod", "max_qod_s"])
    (plan,) = signatures(f"def plan({flat}): pass", "skyroute.planning")
    assert plan.count() == 4 and plan.limit() == ENTRY_LIMIT
    # The same names on another function count one each.
    (other,) = signatures(f"def other({flat}): pass", "skyroute.planning")
    assert other.count() == 7 and other.limit() == LIMIT


def test_a_kernel_module_gives_every_function_the_kernel_limit():
    (f,) = signatures("def helper(a): pass", "skyroute.search._kernel")
    assert f.kernel and f.limit() == KERNEL_LIMIT
    (g,) = signatures("def helper(a): pass", "skyroute.search._driver")
    assert not g.kernel
