"""A small typed IR of shader code: expressions, statements, functions, a module.

One description of the noise (:mod:`designer.export.ir.noise`) is written once with the
builder below and emitted in several languages (:mod:`designer.export.ir.emitters`): HLSL,
WGSL, OSL and GLSL. The IR holds only what those languages share, so that every emitter is a
direct translation:

- scalar types ``float``, ``int``, ``uint`` (32-bit, wrapping), ``bool``; vectors only at a
  function's interface (``vec2``, ``vec3`` parameters read by component, ``ivec2``, ``ivec3``
  cell parameters, a ``color`` result built from three floats), and ``vec2`` sums (``+``,
  ``-``, ``*`` by a float: the complex sums of phasor outputs);
- no ``out``/``inout`` parameters and no assignment to a parameter (WGSL has neither);
- every function has a unique ``name`` (WGSL and OSL emit it); ``overload`` is the name the
  languages with overloading (GLSL, HLSL) give it, e.g. ``gn_noise`` for ``gn_noise_cell``;
- module-level scalar constants and constant arrays, indexed at run time;
- one resource type, ``texture``: the field atlas (:mod:`designer.export.maps`), only as a
  parameter, read texel by texel (:class:`Texel`, a ``vec2`` of its two channels); the
  languages with global resources (HLSL, WGSL) drop the parameter and read their global;
- strict operand types: a binary operator takes two operands of one type (a Python number
  beside an expression takes the expression's type), shifts excepted (the amount is a
  ``uint`` or ``int`` like the value), and conversions are explicit (:func:`cast`).

Python operators build expressions (``a + b``, ``a >> 8``, ``a < b``); a
:class:`FunctionBuilder` collects statements (``let``, ``assign``, ``if_``, ``for_``,
``while_``, ``ret``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

__all__ = [
    "SCALARS",
    "TYPES",
    "Assign",
    "Binary",
    "Break",
    "Call",
    "Cast",
    "Component",
    "ConstArray",
    "Constant",
    "Construct",
    "Declare",
    "Expr",
    "For",
    "Function",
    "FunctionBuilder",
    "If",
    "Index",
    "Literal",
    "Module",
    "Return",
    "Select",
    "Stmt",
    "Texel",
    "Unary",
    "Var",
    "While",
    "builtin",
    "cast",
    "literal",
    "select",
]

SCALARS = ("float", "int", "uint", "bool")
"""The scalar types."""

VECTORS = {
    "vec2": ("float", 2),
    "vec3": ("float", 3),
    "ivec2": ("int", 2),
    "ivec3": ("int", 3),
    "color": ("float", 3),
}
"""Vector types: (component type, size)."""

RESOURCES = ("texture",)
"""Resource types (parameters only): ``texture``, a two-channel float texture read by texel."""

TYPES = SCALARS + tuple(VECTORS) + RESOURCES
"""Every IR type."""

_ARITHMETIC = {"+", "-", "*", "/", "%"}
_BITWISE = {"&", "|", "^"}
_SHIFTS = {"<<", ">>"}
_COMPARISONS = {"<", "<=", ">", ">=", "==", "!="}
_LOGICAL = {"&&", "||"}


class Expr:
    """An expression node of type :attr:`type` (one of :data:`TYPES`); Python operators on
    expressions (and numbers beside them) build :class:`Binary` and :class:`Unary` nodes."""

    type: str

    def _binary(self, op: str, other: object, swapped: bool = False) -> Binary:
        right = _coerce(other, "float" if self.type == "vec2" else self.type)
        left: Expr = self
        if swapped:
            left, right = right, left
        return Binary(op, left, right)

    def __add__(self, other: object) -> Binary:
        return self._binary("+", other)

    def __radd__(self, other: object) -> Binary:
        return self._binary("+", other, True)

    def __sub__(self, other: object) -> Binary:
        return self._binary("-", other)

    def __rsub__(self, other: object) -> Binary:
        return self._binary("-", other, True)

    def __mul__(self, other: object) -> Binary:
        return self._binary("*", other)

    def __rmul__(self, other: object) -> Binary:
        return self._binary("*", other, True)

    def __truediv__(self, other: object) -> Binary:
        return self._binary("/", other)

    def __rtruediv__(self, other: object) -> Binary:
        return self._binary("/", other, True)

    def __mod__(self, other: object) -> Binary:
        return self._binary("%", other)

    def __and__(self, other: object) -> Binary:
        return self._binary("&", other)

    def __or__(self, other: object) -> Binary:
        return self._binary("|", other)

    def __xor__(self, other: object) -> Binary:
        return self._binary("^", other)

    def __rshift__(self, other: object) -> Binary:
        return self._binary(">>", other)

    def __lshift__(self, other: object) -> Binary:
        return self._binary("<<", other)

    def __lt__(self, other: object) -> Binary:
        return self._binary("<", other)

    def __le__(self, other: object) -> Binary:
        return self._binary("<=", other)

    def __gt__(self, other: object) -> Binary:
        return self._binary(">", other)

    def __ge__(self, other: object) -> Binary:
        return self._binary(">=", other)

    def eq(self, other: object) -> Binary:
        """``self == other`` (``==`` itself stays Python's identity test)."""
        return self._binary("==", other)

    def ne(self, other: object) -> Binary:
        """``self != other``."""
        return self._binary("!=", other)

    def and_(self, other: object) -> Binary:
        """Logical ``self && other`` (bools)."""
        return self._binary("&&", other)

    def or_(self, other: object) -> Binary:
        """Logical ``self || other`` (bools)."""
        return self._binary("||", other)

    def __neg__(self) -> Unary:
        return Unary("-", self)

    def __invert__(self) -> Unary:
        return Unary("~", self)

    def not_(self) -> Unary:
        """Logical ``!self``."""
        return Unary("!", self)

    def __getitem__(self, index: int) -> Component:
        return Component(self, index)

    __hash__ = object.__hash__


@dataclass(eq=False)
class Literal(Expr):
    """A number of a scalar type (``bool`` as Python bool)."""

    value: int | float | bool
    type: str

    def __post_init__(self) -> None:
        if self.type not in SCALARS:
            raise TypeError(f"literal of type {self.type}")
        if self.type == "uint" and not 0 <= int(self.value) < 2**32:
            raise ValueError(f"uint literal {self.value} out of range")
        if self.type == "int" and not -(2**31) <= int(self.value) < 2**31:
            raise ValueError(f"int literal {self.value} out of range")


@dataclass(eq=False)
class Var(Expr):
    """A named value: a local variable, a parameter (``parameter=True``, never assigned) or a
    module constant (:class:`Constant`)."""

    name: str
    type: str
    parameter: bool = False


@dataclass(eq=False)
class Binary(Expr):
    """``left op right``."""

    op: str
    left: Expr
    right: Expr
    type: str = field(init=False)

    def __post_init__(self) -> None:
        a, b = self.left.type, self.right.type
        if "vec2" in (a, b):  # the complex sums of phasor outputs: z + z, z - z, w * z
            if (self.op in ("+", "-") and a == b) or (
                self.op == "*" and {a, b} == {"vec2", "float"}
            ):
                self.type = "vec2"
                return
            raise TypeError(f"{a} {self.op} {b}: vec2 takes + and - of vec2, * by a float")
        if self.op in _SHIFTS:
            if a not in ("int", "uint") or b not in ("int", "uint"):
                raise TypeError(f"shift of {a} by {b}")
            self.type = a
            return
        if a != b:
            raise TypeError(f"{a} {self.op} {b}: operand types differ")
        if a not in SCALARS:
            raise TypeError(f"{self.op} on {a}: the IR's arithmetic is scalar")
        if self.op in _COMPARISONS:
            self.type = "bool"
        elif self.op in _LOGICAL:
            if a != "bool":
                raise TypeError(f"{self.op} on {a}")
            self.type = "bool"
        elif self.op in _BITWISE:
            if a not in ("int", "uint"):
                raise TypeError(f"{self.op} on {a}")
            self.type = a
        elif self.op in _ARITHMETIC:
            if a == "bool":
                raise TypeError(f"{self.op} on bool")
            self.type = a
        else:
            raise ValueError(f"unknown operator {self.op}")


@dataclass(eq=False)
class Unary(Expr):
    """``op operand`` for ``-``, ``~`` (int, uint) and ``!`` (bool)."""

    op: str
    operand: Expr
    type: str = field(init=False)

    def __post_init__(self) -> None:
        self.type = self.operand.type


@dataclass(eq=False)
class Call(Expr):
    """A call of a builtin (``function`` a str, see :data:`BUILTINS`) or a :class:`Function`."""

    function: str | Function
    args: tuple[Expr, ...]
    type: str


@dataclass(eq=False)
class Cast(Expr):
    """A conversion: int <-> uint keeps the bits, float -> int truncates, int/uint -> float
    converts the value."""

    operand: Expr
    type: str


@dataclass(eq=False)
class Component(Expr):
    """Component ``index`` (0, 1, 2) of a vector."""

    vector: Expr
    index: int
    type: str = field(init=False)

    def __post_init__(self) -> None:
        if self.vector.type not in VECTORS:
            raise TypeError(f"component of {self.vector.type}")
        self.type = VECTORS[self.vector.type][0]


@dataclass(eq=False)
class Construct(Expr):
    """A vector built from its scalar components."""

    type: str
    args: tuple[Expr, ...]


@dataclass(eq=False)
class Index(Expr):
    """``array[index]`` of a module constant array."""

    array: ConstArray
    index: Expr
    type: str = field(init=False)

    def __post_init__(self) -> None:
        if self.index.type != "int":
            raise TypeError("array index must be int")
        self.type = self.array.type


@dataclass(eq=False)
class Select(Expr):
    """``condition ? if_true : if_false``."""

    condition: Expr
    if_true: Expr
    if_false: Expr
    type: str = field(init=False)

    def __post_init__(self) -> None:
        if self.if_true.type != self.if_false.type or self.condition.type != "bool":
            raise TypeError("select: condition must be bool and both values of one type")
        self.type = self.if_true.type


@dataclass(eq=False)
class Texel(Expr):
    """Texel ``(column, row)`` of a ``texture`` parameter, its two channels as a ``vec2``
    (no filtering; row 0 is the texture file's first scanline). ``width`` and ``rows`` are the
    texture's size in texels (OSL addresses a texel by its centre's texture coordinates)."""

    texture: Expr
    column: Expr
    row: Expr
    width: int
    rows: int
    type: str = field(init=False)

    def __post_init__(self) -> None:
        if self.texture.type != "texture":
            raise TypeError(f"texel of {self.texture.type}")
        if self.column.type != "int" or self.row.type != "int":
            raise TypeError("texel coordinates must be int")
        self.type = "vec2"


BUILTINS: dict[str, str] = {
    "exp": "float",
    "exp2": "float",
    "sqrt": "float",
    "floor": "float",
    "ceil": "float",
    "abs": "float",
    "atan2": "float",
    "max": "same",
    "min": "same",
    "clamp": "same",
    "isnan": "bool",
}
"""The builtin functions every target has, and their result type (``same``: the first
argument's)."""


def _coerce(value: object, kind: str) -> Expr:
    if isinstance(value, Expr):
        return value
    if isinstance(value, (bool, int, float)):
        return literal(value, kind)
    raise TypeError(f"cannot use {value!r} in an expression")


def literal(value: int | float | bool, kind: str) -> Literal:
    """A literal of type ``kind``.

    Parameters
    ----------
    value : int, float or bool
    kind : str
        One of :data:`SCALARS`.

    Returns
    -------
    Literal
    """
    if kind == "float":
        return Literal(float(value), kind)
    if kind in ("int", "uint"):
        if isinstance(value, float) and not value.is_integer():
            raise TypeError(f"{value} is not an integer literal")
        return Literal(int(value), kind)
    return Literal(bool(value), kind)


def cast(kind: str, value: Expr | int | float) -> Expr:
    """``value`` converted to ``kind`` (a Python number becomes a literal of ``kind``).

    Parameters
    ----------
    kind : str
        A scalar type.
    value : Expr or number

    Returns
    -------
    Expr
    """
    if not isinstance(value, Expr):
        return literal(value, kind)
    if value.type == kind:
        return value
    return Cast(value, kind)


def builtin(name: str, *args: Expr | int | float) -> Call:
    """A call of a builtin function (:data:`BUILTINS`); numbers take the first expression's type.

    Parameters
    ----------
    name : str
    *args : Expr or number

    Returns
    -------
    Call
    """
    kind = next((a.type for a in args if isinstance(a, Expr)), "float")
    exprs = tuple(_coerce(a, kind) for a in args)
    result = BUILTINS[name]
    return Call(name, exprs, exprs[0].type if result == "same" else result)


def select(condition: Expr, if_true: Expr | int | float, if_false: Expr | int | float) -> Select:
    """``condition ? if_true : if_false``.

    Parameters
    ----------
    condition : Expr
        A bool.
    if_true, if_false : Expr or number

    Returns
    -------
    Select
    """
    kind = (
        if_true.type
        if isinstance(if_true, Expr)
        else (if_false.type if isinstance(if_false, Expr) else "float")
    )
    return Select(condition, _coerce(if_true, kind), _coerce(if_false, kind))


# --------------------------------------------------------------------------------------------
# Statements


class Stmt:
    """A statement node."""


@dataclass(eq=False)
class Declare(Stmt):
    """``T name = value;`` (``precise``: no contraction of its arithmetic, where the language
    can say so)."""

    var: Var
    value: Expr
    precise: bool = False


@dataclass(eq=False)
class Assign(Stmt):
    """``name = value;``."""

    var: Var
    value: Expr


@dataclass(eq=False)
class If(Stmt):
    """``if (condition) { then } else { otherwise }``."""

    condition: Expr
    then: list[Stmt]
    otherwise: list[Stmt]


@dataclass(eq=False)
class For(Stmt):
    """``for (int var = start; var < stop (<= when inclusive); var += 1) { body }``."""

    var: Var
    start: Expr
    stop: Expr
    inclusive: bool
    body: list[Stmt]


@dataclass(eq=False)
class While(Stmt):
    """``while (condition) { body }``."""

    condition: Expr
    body: list[Stmt]


@dataclass(eq=False)
class Break(Stmt):
    """``break;``."""


@dataclass(eq=False)
class Return(Stmt):
    """``return value;``."""

    value: Expr


# --------------------------------------------------------------------------------------------
# Module


@dataclass(eq=False)
class Constant:
    """A module scalar constant ``name = value`` (read through :attr:`var`)."""

    name: str
    type: str
    value: int | float | bool
    comment: str = ""

    @property
    def var(self) -> Var:
        """The constant as an expression."""
        return Var(self.name, self.type)


@dataclass(eq=False)
class ConstArray:
    """A module constant array of scalars, indexed at run time."""

    name: str
    type: str
    values: tuple[int | float, ...]
    comment: str = ""

    def __getitem__(self, index: Expr | int) -> Index:
        return Index(self, index if isinstance(index, Expr) else literal(index, "int"))


@dataclass(eq=False)
class Function:
    """A function: unique ``name``, ``overload`` (the name in languages with overloading),
    typed parameters, result type, body; ``public`` functions are the user's API."""

    name: str
    overload: str
    params: tuple[Var, ...]
    result: str
    body: list[Stmt]
    public: bool = False
    doc: str = ""

    def __call__(self, *args: Expr | int | float) -> Call:
        if len(args) != len(self.params):
            raise TypeError(f"{self.name}: {len(args)} arguments for {len(self.params)}")
        exprs = tuple(_coerce(a, p.type) for a, p in zip(args, self.params, strict=True))
        for expr, param in zip(exprs, self.params, strict=True):
            if expr.type != param.type:
                raise TypeError(f"{self.name}({param.name}): {expr.type} for {param.type}")
        return Call(self, exprs, self.result)


@dataclass(eq=False)
class Module:
    """Constants, arrays and functions (in definition order: callees first)."""

    constants: list[Constant] = field(default_factory=list)
    arrays: list[ConstArray] = field(default_factory=list)
    functions: list[Function] = field(default_factory=list)

    def constant(self, name: str, kind: str, value: int | float | bool, comment: str = "") -> Var:
        """Add a scalar constant; returns it as an expression.

        Parameters
        ----------
        name : str
        kind : str
        value : number
        comment : str

        Returns
        -------
        Var
        """
        literal(value, kind)  # range check
        self.constants.append(Constant(name, kind, value, comment))
        return Var(name, kind)

    def array(
        self, name: str, kind: str, values: Sequence[int | float], comment: str = ""
    ) -> ConstArray:
        """Add a constant array.

        Parameters
        ----------
        name : str
        kind : str
        values : sequence of number
        comment : str

        Returns
        -------
        ConstArray
        """
        table = ConstArray(name, kind, tuple(values), comment)
        self.arrays.append(table)
        return table

    @contextmanager
    def function(
        self,
        name: str,
        result: str,
        params: Sequence[tuple[str, str]],
        *,
        overload: str | None = None,
        public: bool = False,
        doc: str = "",
    ) -> Iterator[FunctionBuilder]:
        """Define a function in a ``with`` block; it is added to the module at the block's end.

        Parameters
        ----------
        name : str
        result : str
        params : sequence of (name, type)
        overload : str, optional
            Name where the language overloads (default ``name``).
        public : bool
        doc : str
            One line for the comment above it.

        Yields
        ------
        FunctionBuilder
        """
        builder = FunctionBuilder(
            Function(
                name,
                overload or name,
                tuple(Var(n, t, True) for n, t in params),
                result,
                [],
                public,
                doc,
            )
        )
        yield builder
        if builder.stack != [builder.function.body]:
            raise RuntimeError(f"{name}: unclosed block")
        self.functions.append(builder.function)

    def lookup(self, name: str) -> Function:
        """The function of that unique name.

        Parameters
        ----------
        name : str

        Returns
        -------
        Function
        """
        for function in self.functions:
            if function.name == name:
                return function
        raise KeyError(name)


class FunctionBuilder:
    """Collects a function's statements; blocks are ``with`` contexts."""

    def __init__(self, function: Function) -> None:
        self.function = function
        self.stack: list[list[Stmt]] = [function.body]
        self.names: set[str] = {p.name for p in function.params}
        self.pending_if: If | None = None

    @property
    def params(self) -> tuple[Var, ...]:
        """The parameters as expressions."""
        return self.function.params

    def _add(self, statement: Stmt) -> None:
        self.stack[-1].append(statement)
        self.pending_if = statement if isinstance(statement, If) else None

    def _fresh(self, name: str) -> str:
        candidate, n = name, 1
        while candidate in self.names:
            n += 1
            candidate = f"{name}{n}"
        self.names.add(candidate)
        return candidate

    def let(
        self, name: str, value: Expr | int | float, kind: str | None = None, precise: bool = False
    ) -> Var:
        """Declare a local variable (a fresh name if taken) initialised to ``value``.

        Parameters
        ----------
        name : str
        value : Expr or number
        kind : str, optional
            Needed when ``value`` is a number.
        precise : bool

        Returns
        -------
        Var
        """
        expr = _coerce(value, kind or "float") if not isinstance(value, Expr) else value
        if kind is not None and expr.type != kind:
            raise TypeError(f"{name}: {expr.type} for {kind}")
        var = Var(self._fresh(name), expr.type)
        self._add(Declare(var, expr, precise))
        return var

    def assign(self, var: Var, value: Expr | int | float) -> None:
        """``var = value``.

        Parameters
        ----------
        var : Var
            A local variable.
        value : Expr or number
        """
        if var.parameter:
            raise TypeError(f"{var.name}: a parameter is never assigned")
        expr = _coerce(value, var.type)
        if expr.type != var.type:
            raise TypeError(f"{var.name} = {expr.type}")
        self._add(Assign(var, expr))

    def ret(self, value: Expr | int | float) -> None:
        """``return value``.

        Parameters
        ----------
        value : Expr or number
        """
        expr = _coerce(value, self.function.result)
        if expr.type != self.function.result:
            raise TypeError(f"{self.function.name}: returns {expr.type}")
        self._add(Return(expr))

    def break_(self) -> None:
        """``break``."""
        self._add(Break())

    @contextmanager
    def _block(self, body: list[Stmt]) -> Iterator[None]:
        self.stack.append(body)
        yield
        self.stack.pop()

    @contextmanager
    def if_(self, condition: Expr) -> Iterator[None]:
        """``if (condition) { ... }``; an :meth:`else_` block may follow at once.

        Parameters
        ----------
        condition : Expr

        Yields
        ------
        None
        """
        statement = If(condition, [], [])
        self._add(statement)
        with self._block(statement.then):
            yield
        self.pending_if = statement

    @contextmanager
    def else_(self) -> Iterator[None]:
        """The ``else`` block of the :meth:`if_` just closed.

        Yields
        ------
        None
        """
        statement = self.pending_if
        if statement is None:
            raise RuntimeError("else_ without if_")
        self.pending_if = None
        with self._block(statement.otherwise):
            yield

    @contextmanager
    def for_(
        self, name: str, start: Expr | int, stop: Expr | int, inclusive: bool = False
    ) -> Iterator[Var]:
        """``for (int name = start; name < stop; ++name)`` (``<=`` when inclusive).

        Parameters
        ----------
        name : str
        start, stop : Expr or int
        inclusive : bool

        Yields
        ------
        Var
            The loop variable (int; never assigned in the body).
        """
        var = Var(self._fresh(name), "int")
        statement = For(var, _coerce(start, "int"), _coerce(stop, "int"), inclusive, [])
        self._add(statement)
        with self._block(statement.body):
            yield var
        self.pending_if = None

    @contextmanager
    def while_(self, condition: Expr) -> Iterator[None]:
        """``while (condition) { ... }``.

        Parameters
        ----------
        condition : Expr

        Yields
        ------
        None
        """
        statement = While(condition, [])
        self._add(statement)
        with self._block(statement.body):
            yield
        self.pending_if = None
