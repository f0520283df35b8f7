"""Emit an IR :class:`~designer.export.ir.nodes.Module` as GLSL, HLSL, WGSL or OSL source.

One :class:`Emitter` subclass per language; each translates node by node (every binary
operation parenthesised, so no precedence rule of any language matters). What differs:

=========  ==========================================================================
GLSL       ``const`` scalars and arrays; overloads; ``precise`` spelt ``GN_PRECISE``
           (defined by the file's template: ``precise`` from GLSL 4.00 / ES 3.20);
           a ``texture`` parameter is a ``sampler2D`` read by ``texelFetch``
HLSL       ``static const``; overloads; ``precise``; ``(T)(x)`` casts; ``texture``
           parameters dropped: texels are ``GN_FIELD_ATLAS.Load`` of the global the
           template declares, at row ``GN_FIELD_ROW(row)`` (the template's macro: the row,
           or counted from the bottom with ``GN_FIELD_ATLAS_FLIP_Y``)
WGSL       ``const`` scalars, ``var<private>`` arrays; unique names (no overloads);
           ``select``; shift amounts ``u32``; ``x != x`` for ``isnan``; ``texture``
           parameters dropped: ``textureLoad`` of the template's ``u_field_atlas``
OSL        no globals: scalars as ``#define``, each array declared inside the functions
           that read it; no ``uint`` (the bits live in an ``int``: ``+ - * ^ & | <<``
           are the same bits in two's complement, ``>>`` is made logical with a mask,
           literals are written as their signed equivalent); no ``bool`` (``int``);
           ``ivec`` parameters as one ``int`` each (``cell_x``, ``cell_y``); vectors as
           ``point`` / ``color``, components ``p[0]``; unique names; a ``texture``
           is a ``string`` (the file), a texel ``texture(file, s, t)`` at its centre
           with ``"interp", "closest"``
=========  ==========================================================================
"""

from __future__ import annotations

from typing import ClassVar, TypeVar

import numpy as np

from .nodes import (
    VECTORS,
    Assign,
    Binary,
    Break,
    Call,
    Cast,
    Component,
    ConstArray,
    Construct,
    Declare,
    Expr,
    For,
    Function,
    If,
    Index,
    Literal,
    Module,
    Return,
    Select,
    Stmt,
    Texel,
    Unary,
    Var,
    While,
)

__all__ = [
    "EMITTERS",
    "Emitter",
    "GlslEmitter",
    "HlslEmitter",
    "OslEmitter",
    "WgslEmitter",
    "emit",
    "float_literal",
]

INDENT = "    "

_Node = TypeVar("_Node", bound=Expr)


def float_literal(value: float) -> str:
    """A decimal that reads back as ``float32(value)`` exactly, with a point or an exponent
    (``1.0``, ``0.10000000149011612``, ``1e-30``).

    Parameters
    ----------
    value : float

    Returns
    -------
    str
    """
    single = np.float32(value)
    if not np.isfinite(single):
        raise ValueError(f"{value} is not a finite float32")
    # the float64 repr of the float32 value parses to exactly that value whether a compiler
    # rounds the decimal to float32 directly or through float64 (bit-exact tables)
    text = repr(float(single))
    if "e" not in text and "." not in text:
        text += ".0"
    return text


class Emitter:
    """The shared translation; subclasses give the spelling of a language."""

    language = ""
    type_names: ClassVar[dict[str, str]] = {}
    overloads = True
    global_resources = False
    """Whether ``texture`` parameters are dropped (the language reads a global resource)."""

    def __init__(self, module: Module) -> None:
        self.module = module
        self.function: Function | None = None

    # ---- names and types

    def function_name(self, function: Function) -> str:
        """The name a function is declared and called by.

        Parameters
        ----------
        function : Function

        Returns
        -------
        str
        """
        return function.overload if self.overloads else function.name

    def type_name(self, kind: str) -> str:
        """The language's name of an IR type.

        Parameters
        ----------
        kind : str

        Returns
        -------
        str
        """
        return self.type_names[kind]

    # ---- expressions

    def literal(self, node: Literal) -> str:
        """A literal.

        Parameters
        ----------
        node : Literal

        Returns
        -------
        str
        """
        if node.type == "bool":
            return "true" if node.value else "false"
        if node.type == "float":
            text = float_literal(float(node.value))
        elif node.type == "uint":
            text = f"{int(node.value)}u"
        else:
            text = str(int(node.value))
        return f"({text})" if text.startswith("-") else text

    def binary(self, node: Binary) -> str:
        """A binary operation, parenthesised.

        Parameters
        ----------
        node : Binary

        Returns
        -------
        str
        """
        return f"({self.expr(node.left)} {node.op} {self.expr(node.right)})"

    def cast(self, node: Cast) -> str:
        """A conversion.

        Parameters
        ----------
        node : Cast

        Returns
        -------
        str
        """
        return f"{self.type_name(node.type)}({self.expr(node.operand)})"

    def select(self, node: Select) -> str:
        """``c ? a : b``.

        Parameters
        ----------
        node : Select

        Returns
        -------
        str
        """
        return (
            f"({self.expr(node.condition)} ? {self.expr(node.if_true)} : "
            f"{self.expr(node.if_false)})"
        )

    def component(self, node: Component) -> str:
        """A vector's component.

        Parameters
        ----------
        node : Component

        Returns
        -------
        str
        """
        return f"{self.expr(node.vector)}.{'xyz'[node.index]}"

    def construct(self, node: Construct) -> str:
        """A vector from components.

        Parameters
        ----------
        node : Construct

        Returns
        -------
        str
        """
        return f"{self.type_name(node.type)}({', '.join(self.expr(a) for a in node.args)})"

    def call_builtin(self, name: str, args: list[str], node: Call) -> str:
        """A builtin call.

        Parameters
        ----------
        name : str
        args : list of str
        node : Call

        Returns
        -------
        str
        """
        return f"{name}({', '.join(args)})"

    def call_args(self, node: Call) -> list[str]:
        """The emitted arguments of a call.

        Parameters
        ----------
        node : Call

        Returns
        -------
        list of str
        """
        return [self.expr(a) for a in self.kept(node.args)]

    def index(self, node: Index) -> str:
        """``array[i]``.

        Parameters
        ----------
        node : Index

        Returns
        -------
        str
        """
        return f"{node.array.name}[{self.expr(node.index)}]"

    def texel(self, node: Texel) -> str:
        """A texel read of the field atlas (two channels).

        Parameters
        ----------
        node : Texel

        Returns
        -------
        str
        """
        raise TypeError(f"{self.language}: no texture reads")

    def kept(self, params: tuple[_Node, ...]) -> list[_Node]:
        """The parameters (or arguments) the language spells: all, or all but the
        ``texture`` ones where it reads a global resource.

        Parameters
        ----------
        params : tuple of Var or Expr

        Returns
        -------
        list of Expr
        """
        if not self.global_resources:
            return list(params)
        return [p for p in params if p.type != "texture"]

    def variable(self, node: Var) -> str:
        """A variable's name.

        Parameters
        ----------
        node : Var

        Returns
        -------
        str
        """
        return node.name

    def expr(self, node: Expr) -> str:
        """Any expression.

        Parameters
        ----------
        node : Expr

        Returns
        -------
        str
        """
        if isinstance(node, Literal):
            return self.literal(node)
        if isinstance(node, Var):
            return self.variable(node)
        if isinstance(node, Binary):
            return self.binary(node)
        if isinstance(node, Unary):
            return f"({node.op}{self.expr(node.operand)})"
        if isinstance(node, Cast):
            return self.cast(node)
        if isinstance(node, Select):
            return self.select(node)
        if isinstance(node, Component):
            return self.component(node)
        if isinstance(node, Construct):
            return self.construct(node)
        if isinstance(node, Index):
            return self.index(node)
        if isinstance(node, Texel):
            return self.texel(node)
        if isinstance(node, Call):
            if isinstance(node.function, str):
                return self.call_builtin(node.function, [self.expr(a) for a in node.args], node)
            return f"{self.function_name(node.function)}({', '.join(self.call_args(node))})"
        raise TypeError(f"unknown expression {node!r}")

    # ---- statements

    def declare(self, node: Declare) -> str:
        """A local declaration.

        Parameters
        ----------
        node : Declare

        Returns
        -------
        str
        """
        prefix = "precise " if node.precise else ""
        return f"{prefix}{self.type_name(node.var.type)} {node.var.name} = {self.expr(node.value)};"

    def for_header(self, node: For) -> str:
        """A counting loop's header.

        Parameters
        ----------
        node : For

        Returns
        -------
        str
        """
        name = node.var.name
        op = "<=" if node.inclusive else "<"
        return (
            f"for (int {name} = {self.expr(node.start)}; {name} {op} "
            f"{self.expr(node.stop)}; ++{name}) {{"
        )

    def condition(self, node: Expr) -> str:
        """A condition of ``if`` / ``while`` (without outer parentheses).

        Parameters
        ----------
        node : Expr

        Returns
        -------
        str
        """
        text = self.expr(node)
        return text[1:-1] if isinstance(node, Binary) else text

    def statements(self, body: list[Stmt], depth: int) -> list[str]:
        """Statements, indented.

        Parameters
        ----------
        body : list of Stmt
        depth : int

        Returns
        -------
        list of str
        """
        pad = INDENT * depth
        lines: list[str] = []
        for node in body:
            if isinstance(node, Declare):
                lines.append(pad + self.declare(node))
            elif isinstance(node, Assign):
                lines.append(f"{pad}{node.var.name} = {self.expr(node.value)};")
            elif isinstance(node, If):
                lines.append(f"{pad}if ({self.condition(node.condition)}) {{")
                lines += self.statements(node.then, depth + 1)
                if node.otherwise:
                    lines.append(f"{pad}}} else {{")
                    lines += self.statements(node.otherwise, depth + 1)
                lines.append(pad + "}")
            elif isinstance(node, For):
                lines.append(pad + self.for_header(node))
                lines += self.statements(node.body, depth + 1)
                lines.append(pad + "}")
            elif isinstance(node, While):
                lines.append(f"{pad}while ({self.condition(node.condition)}) {{")
                lines += self.statements(node.body, depth + 1)
                lines.append(pad + "}")
            elif isinstance(node, Break):
                lines.append(pad + "break;")
            elif isinstance(node, Return):
                lines.append(f"{pad}return {self.expr(node.value)};")
            else:
                raise TypeError(f"unknown statement {node!r}")
        return lines

    # ---- declarations

    def parameters(self, function: Function) -> str:
        """A function's parameter list.

        Parameters
        ----------
        function : Function

        Returns
        -------
        str
        """
        return ", ".join(f"{self.type_name(p.type)} {p.name}" for p in self.kept(function.params))

    def signature(self, function: Function) -> str:
        """A function's declaration line, up to ``{``.

        Parameters
        ----------
        function : Function

        Returns
        -------
        str
        """
        return (
            f"{self.type_name(function.result)} {self.function_name(function)}"
            f"({self.parameters(function)}) {{"
        )

    def prologue(self, function: Function) -> list[str]:
        """Lines at the start of a function's body (OSL: its arrays).

        Parameters
        ----------
        function : Function

        Returns
        -------
        list of str
        """
        return []

    def function_text(self, function: Function) -> str:
        """One function.

        Parameters
        ----------
        function : Function

        Returns
        -------
        str
        """
        self.function = function
        lines = [f"// {function.doc}"] if function.doc else []
        lines.append(self.signature(function))
        lines += self.prologue(function)
        lines += self.statements(function.body, 1)
        lines.append("}")
        self.function = None
        return "\n".join(lines)

    def constant_line(self, name: str, kind: str, value: int | float | bool) -> str:
        """A module scalar constant.

        Parameters
        ----------
        name : str
        kind : str
        value : number

        Returns
        -------
        str
        """
        return f"const {self.type_name(kind)} {name} = {self.literal(Literal(value, kind))};"

    def array_items(self, table: ConstArray) -> str:
        """An array's items, comma-separated.

        Parameters
        ----------
        table : ConstArray

        Returns
        -------
        str
        """
        return ", ".join(self.literal(Literal(v, table.type)) for v in table.values)

    def array_line(self, table: ConstArray) -> str:
        """A module constant array.

        Parameters
        ----------
        table : ConstArray

        Returns
        -------
        str
        """
        kind, n = self.type_name(table.type), len(table.values)
        return f"const {kind} {table.name}[{n}] = {kind}[{n}]({self.array_items(table)});"

    def prelude(self) -> list[str]:
        """Helper definitions the language needs before everything else.

        Returns
        -------
        list of str
        """
        return []

    def emit(self) -> str:
        """The whole module: constants, arrays, functions.

        Returns
        -------
        str
            Ending with a line end.
        """
        blocks: list[str] = []
        prelude = self.prelude()
        if prelude:
            blocks.append("\n".join(prelude))
        lines = []
        for constant in self.module.constants:
            comment = f"  // {constant.comment}" if constant.comment else ""
            lines.append(self.constant_line(constant.name, constant.type, constant.value) + comment)
        if lines:
            blocks.append("\n".join(lines))
        arrays = [self.array_line(t) for t in self.module.arrays]
        arrays = [line for line in arrays if line]
        if arrays:
            blocks.append("\n".join(arrays))
        blocks += [self.function_text(f) for f in self.module.functions]
        return "\n\n".join(blocks) + "\n"


class GlslEmitter(Emitter):
    """GLSL 3.30+ / ES 3.00 (``GN_PRECISE`` defined by the including template)."""

    def call_builtin(self, name: str, args: list[str], node: Call) -> str:
        return super().call_builtin("atan" if name == "atan2" else name, args, node)

    language = "glsl"
    type_names: ClassVar[dict[str, str]] = {
        "float": "float",
        "int": "int",
        "uint": "uint",
        "bool": "bool",
        "vec2": "vec2",
        "vec3": "vec3",
        "ivec2": "ivec2",
        "ivec3": "ivec3",
        "color": "vec3",
        "texture": "sampler2D",
    }

    def texel(self, node: Texel) -> str:
        return (
            f"texelFetch({self.expr(node.texture)}, ivec2({self.expr(node.column)}, "
            f"{self.expr(node.row)}), 0).xy"
        )

    def declare(self, node: Declare) -> str:
        prefix = "GN_PRECISE " if node.precise else ""
        return f"{prefix}{self.type_name(node.var.type)} {node.var.name} = {self.expr(node.value)};"


class HlslEmitter(Emitter):
    """HLSL, shader model 5 (Unity, Unreal; glslang's HLSL front end)."""

    language = "hlsl"
    global_resources = True
    type_names: ClassVar[dict[str, str]] = {
        "float": "float",
        "int": "int",
        "uint": "uint",
        "bool": "bool",
        "vec2": "float2",
        "vec3": "float3",
        "ivec2": "int2",
        "ivec3": "int3",
        "color": "float3",
    }

    def cast(self, node: Cast) -> str:
        return f"(({self.type_name(node.type)})({self.expr(node.operand)}))"

    def texel(self, node: Texel) -> str:
        return (
            f"GN_FIELD_ATLAS.Load(int3({self.expr(node.column)}, "
            f"GN_FIELD_ROW({self.expr(node.row)}), 0)).xy"
        )

    def constant_line(self, name: str, kind: str, value: int | float | bool) -> str:
        return "static " + super().constant_line(name, kind, value)

    def array_line(self, table: ConstArray) -> str:
        kind, n = self.type_name(table.type), len(table.values)
        return f"static const {kind} {table.name}[{n}] = {{{self.array_items(table)}}};"


class WgslEmitter(Emitter):
    """WGSL (WebGPU; three.js's WGSL nodes)."""

    language = "wgsl"
    overloads = False
    global_resources = True
    type_names: ClassVar[dict[str, str]] = {
        "float": "f32",
        "int": "i32",
        "uint": "u32",
        "bool": "bool",
        "vec2": "vec2<f32>",
        "vec3": "vec3<f32>",
        "ivec2": "vec2<i32>",
        "ivec3": "vec3<i32>",
        "color": "vec3<f32>",
    }

    def literal(self, node: Literal) -> str:
        if node.type == "float":
            text = float_literal(float(node.value)) + "f"
        elif node.type == "int":
            text = f"{int(node.value)}i"
        else:
            return super().literal(node)
        return f"({text})" if text.startswith("-") else text

    def binary(self, node: Binary) -> str:
        if node.op in ("<<", ">>") and node.right.type != "uint":
            return f"({self.expr(node.left)} {node.op} u32({self.expr(node.right)}))"
        return super().binary(node)

    def select(self, node: Select) -> str:
        return (
            f"select({self.expr(node.if_false)}, {self.expr(node.if_true)}, "
            f"{self.expr(node.condition)})"
        )

    def texel(self, node: Texel) -> str:
        return (
            f"textureLoad(u_field_atlas, vec2<i32>({self.expr(node.column)}, "
            f"{self.expr(node.row)}), 0).xy"
        )

    def call_builtin(self, name: str, args: list[str], node: Call) -> str:
        if name == "isnan":
            return f"({args[0]} != {args[0]})"
        return super().call_builtin(name, args, node)

    def declare(self, node: Declare) -> str:
        return f"var {node.var.name}: {self.type_name(node.var.type)} = {self.expr(node.value)};"

    def for_header(self, node: For) -> str:
        name = node.var.name
        op = "<=" if node.inclusive else "<"
        return (
            f"for (var {name}: i32 = {self.expr(node.start)}; {name} {op} "
            f"{self.expr(node.stop)}; {name} = {name} + 1) {{"
        )

    def parameters(self, function: Function) -> str:
        return ", ".join(f"{p.name}: {self.type_name(p.type)}" for p in self.kept(function.params))

    def signature(self, function: Function) -> str:
        return (
            f"fn {self.function_name(function)}({self.parameters(function)}) -> "
            f"{self.type_name(function.result)} {{"
        )

    def constant_line(self, name: str, kind: str, value: int | float | bool) -> str:
        return f"const {name}: {self.type_name(kind)} = {self.literal(Literal(value, kind))};"

    def array_line(self, table: ConstArray) -> str:
        kind = f"array<{self.type_name(table.type)}, {len(table.values)}>"
        return f"var<private> {table.name}: {kind} = {kind}({self.array_items(table)});"


def _signed(value: int) -> int:
    """A uint32's bits as an int32."""
    return value - 2**32 if value >= 2**31 else value


class OslEmitter(Emitter):
    """Open Shading Language 1.x (Blender Cycles, RenderMan, Arnold)."""

    language = "osl"
    overloads = False
    type_names: ClassVar[dict[str, str]] = {
        "float": "float",
        "int": "int",
        "uint": "int",
        "bool": "int",
        "vec2": "point",
        "vec3": "point",
        "color": "color",
        "texture": "string",
    }

    def texel(self, node: Texel) -> str:
        return (
            f"_gn_atlas_texel({self.expr(node.texture)}, {self.expr(node.column)}, "
            f"{self.expr(node.row)}, {float_literal(node.width)}, {float_literal(node.rows)})"
        )

    def literal(self, node: Literal) -> str:
        if node.type == "bool":
            return "1" if node.value else "0"
        if node.type in ("int", "uint"):
            value = _signed(int(node.value)) if node.type == "uint" else int(node.value)
            if value == -(2**31):
                return "(-2147483647 - 1)"
            return f"({value})" if value < 0 else str(value)
        return super().literal(node)

    def binary(self, node: Binary) -> str:
        left, right = self.expr(node.left), self.expr(node.right)
        if node.left.type == "uint":
            if node.op == ">>":
                if isinstance(node.right, Literal):
                    shift = int(node.right.value)
                    if shift == 0:
                        return left
                    mask = (1 << (32 - shift)) - 1
                    return f"(({left} >> {shift}) & {mask})"
                return f"_gn_shift_right({left}, {right})"
            if node.op in ("/", "%", "<", "<=", ">", ">="):
                raise TypeError(f"OSL has no uint: the IR's {node.op} on uint cannot be emitted")
        return f"({left} {node.op} {right})"

    def cast(self, node: Cast) -> str:
        source, target = node.operand.type, node.type
        if {source, target} <= {"int", "uint"}:
            return self.expr(node.operand)
        if source == "uint":
            operand = node.operand
            if not (
                isinstance(operand, Binary)
                and operand.op == ">>"
                and isinstance(operand.right, Literal)
                and int(operand.right.value) >= 1
            ):
                raise TypeError("OSL: a uint converted to float must be a shifted (positive) value")
        return f"(({self.type_name(target)})({self.expr(node.operand)}))"

    def component(self, node: Component) -> str:
        vector = node.vector
        if vector.type in ("ivec2", "ivec3"):
            if not isinstance(vector, Var):
                raise TypeError("OSL: an int vector is read only as a parameter")
            return f"{vector.name}_{'xyz'[node.index]}"
        return f"{self.expr(vector)}[{node.index}]"

    def construct(self, node: Construct) -> str:
        if node.type in ("ivec2", "ivec3"):
            raise TypeError("OSL: int vectors exist only as call arguments")
        args = [self.expr(a) for a in node.args]
        if node.type == "vec2":
            args.append("0.0")
        return f"{self.type_name(node.type)}({', '.join(args)})"

    def call_args(self, node: Call) -> list[str]:
        args: list[str] = []
        for arg in node.args:
            if arg.type in ("ivec2", "ivec3"):
                size = VECTORS[arg.type][1]
                if isinstance(arg, Construct):
                    args += [self.expr(a) for a in arg.args]
                elif isinstance(arg, Var):
                    args += [f"{arg.name}_{'xyz'[i]}" for i in range(size)]
                else:
                    raise TypeError("OSL: an int vector argument must be built or passed on")
            else:
                args.append(self.expr(arg))
        return args

    def call_builtin(self, name: str, args: list[str], node: Call) -> str:
        if name in ("max", "min") and node.type == "int":
            op = ">" if name == "max" else "<"
            return f"(({args[0]}) {op} ({args[1]}) ? ({args[0]}) : ({args[1]}))"
        return super().call_builtin(name, args, node)

    def declare(self, node: Declare) -> str:
        return f"{self.type_name(node.var.type)} {node.var.name} = {self.expr(node.value)};"

    def for_header(self, node: For) -> str:
        name = node.var.name
        op = "<=" if node.inclusive else "<"
        return (
            f"for (int {name} = {self.expr(node.start)}; {name} {op} "
            f"{self.expr(node.stop)}; {name} += 1) {{"
        )

    def parameters(self, function: Function) -> str:
        parts: list[str] = []
        for p in function.params:
            if p.type in ("ivec2", "ivec3"):
                parts += [f"int {p.name}_{'xyz'[i]}" for i in range(VECTORS[p.type][1])]
            elif p.name == "surface_normal":
                parts.append(f"vector {p.name}")
            else:
                parts.append(f"{self.type_name(p.type)} {p.name}")
        return ", ".join(parts)

    def constant_line(self, name: str, kind: str, value: int | float | bool) -> str:
        return f"#define {name} {self.literal(Literal(value, kind))}"

    def array_line(self, table: ConstArray) -> str:
        return ""  # declared inside each function that reads it (prologue)

    def prologue(self, function: Function) -> list[str]:
        used: list[ConstArray] = []

        def visit(node: object) -> None:
            if isinstance(node, Index) and node.array not in used:
                used.append(node.array)
            if isinstance(node, (Expr, Stmt)):
                for value in vars(node).values():
                    if isinstance(value, (list, tuple)):
                        for item in value:
                            visit(item)
                    elif isinstance(value, (Expr, Stmt)):
                        visit(value)

        for statement in function.body:
            visit(statement)
        return [
            f"{INDENT}{self.type_name(t.type)} {t.name}[{len(t.values)}] = "
            f"{{{self.array_items(t)}}};"
            for t in used
        ]

    def prelude(self) -> list[str]:
        lines = [
            "// OSL has no unsigned int: the 32-bit hash keeps its bits in an int (two's",
            "// complement: + - * ^ & | << give the same bits); >> is made logical.",
            "int _gn_shift_right(int value, int shift) {",
            f"{INDENT}return shift == 0 ? value : ((value >> shift) & ~((-1) << (32 - shift)));",
            "}",
        ]
        if any(p.type == "texture" for f in self.module.functions for p in f.params):
            lines += [
                "",
                "// texel (column, row) of the field atlas file, channels (R, G): the texture",
                "// lookup at the texel's centre, nearest texel, no filter width (no blur)",
                "point _gn_atlas_texel(string atlas, int column, int row, float width, "
                "float rows) {",
                f"{INDENT}color texel = texture(atlas, (column + 0.5) / width, (row + 0.5) / rows,",
                f'{INDENT}{INDENT}"interp", "closest", "width", 0.0, "wrap", "clamp");',
                f"{INDENT}return point(texel[0], texel[1], 0.0);",
                "}",
            ]
        return lines


EMITTERS: dict[str, type[Emitter]] = {
    "glsl": GlslEmitter,
    "hlsl": HlslEmitter,
    "wgsl": WgslEmitter,
    "osl": OslEmitter,
}
"""The emitter of each language, by name."""


def emit(module: Module, language: str) -> str:
    """A module's source in ``language``.

    Parameters
    ----------
    module : Module
    language : {"glsl", "hlsl", "wgsl", "osl"}

    Returns
    -------
    str
        Ending with a line end.
    """
    return EMITTERS[language](module).emit()
