"""Sphinx extension: the command-line reference, generated from the typer app.

The directive ``cli-reference`` (no arguments) turns ``designer.cli.app`` into its click
command (``typer.main.get_command``) and writes the program's usage and help, then one
section per command (``gabor-designer render``, ...; anchor ``cli-render``) with its help,
its usage line and a table of every argument and option with its help text, exactly as
``--help`` gives them (defaults and *required* included). Examples in a help text (lines that
start with ``Example:``) are set as code.

A command or option without help text is a build warning (an error with ``-W``).
"""

from __future__ import annotations

from typing import Any

import typer
from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

PROGRAM = "gabor-designer"


def command_tree() -> tuple[Any, Any, list[tuple[str, Any]]]:
    """The click group of the typer app, its context, and its commands in listing order.

    Typer builds on its own copy of click (``typer._click``), so the objects are used through
    click's public methods (``list_commands``, ``get_command``, ``context_class``) only.
    """
    from designer.cli import app

    group: Any = typer.main.get_command(app)
    if not hasattr(group, "list_commands"):
        raise TypeError("designer.cli.app is not a command group")
    context = group.context_class(group, info_name=PROGRAM)
    commands = []
    for name in group.list_commands(context):
        command = group.get_command(context, name)
        if command is not None and not command.hidden:
            commands.append((name, command))
    return group, context, commands


def _help_nodes(text: str) -> list[nodes.Node]:
    """Paragraphs of a help text; ``Example: ...`` lines become literal blocks."""
    result: list[nodes.Node] = []
    for block in text.strip().split("\n\n"):
        lines = [line.strip() for line in block.splitlines() if line.strip() not in ("", "\b")]
        if not lines:
            continue
        prose: list[str] = []
        for line in lines:
            if line.lower().startswith("example:"):
                if prose:
                    result.append(nodes.paragraph(text=" ".join(prose)))
                    prose = []
                result.append(nodes.paragraph(text="Example:"))
                code = line.split(":", 1)[1].strip()
                result.append(nodes.literal_block(code, code, language="sh"))
            else:
                prose.append(line)
        if prose:
            result.append(nodes.paragraph(text=" ".join(prose)))
    return result


def _parameter_table(rows: list[tuple[str, str, str]]) -> nodes.table:
    table = nodes.table(classes=["gabor-cli-table"])
    group = nodes.tgroup(cols=3)
    table += group
    for width in (22, 9, 60):
        group += nodes.colspec(colwidth=width)
    head = nodes.thead()
    group += head
    header = nodes.row()
    for name in ("parameter", "kind", "help"):
        entry = nodes.entry()
        entry += nodes.paragraph(text=name)
        header += entry
    head += header
    body = nodes.tbody()
    group += body
    for name, kind, text in rows:
        row = nodes.row()
        entry = nodes.entry()
        paragraph = nodes.paragraph()
        paragraph += nodes.literal(text=name, classes=["gabor-cli-param"])
        entry += paragraph
        row += entry
        for value in (kind, text):
            entry = nodes.entry()
            entry += nodes.paragraph(text=value)
            row += entry
        body += row
    return table


class CliReference(SphinxDirective):
    """``.. cli-reference::``: the program's usage, then a section per command."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        self.env.note_dependency(__file__)  # a changed extension re-renders its page
        from pathlib import Path

        import designer.cli

        for source in sorted(Path(designer.cli.__file__).parent.glob("*.py")):
            self.env.note_dependency(str(source))  # the package's command modules
        group, context, commands = command_tree()
        result: list[nodes.Node] = []
        usage = f"{PROGRAM} [OPTIONS] COMMAND [ARGS]..."
        result.append(nodes.literal_block(usage, usage, language="text"))
        result.extend(_help_nodes(group.help or ""))
        summary = nodes.bullet_list()
        for name, command in commands:
            item = nodes.list_item()
            paragraph = nodes.paragraph()
            reference = nodes.reference("", "", internal=True, refid=f"cli-{name}")
            reference += nodes.literal(text=f"{PROGRAM} {name}")
            paragraph += reference
            paragraph += nodes.Text(": " + command.get_short_help_str(limit=200))
            item += paragraph
            summary += item
        result.append(summary)

        for name, command in commands:
            sub = command.context_class(command, info_name=name, parent=context)
            section = nodes.section(ids=[f"cli-{name}"])
            title = nodes.title()
            title += nodes.literal(text=f"{PROGRAM} {name}")
            section += title
            if not (command.help or "").strip():
                logger.warning(
                    "cli reference: command %r has no help text",
                    name,
                    location=(self.env.docname, self.lineno),
                )
            section += _help_nodes(command.help or "")
            line = f"{PROGRAM} {name} " + " ".join(command.collect_usage_pieces(sub))
            section += nodes.literal_block(line, line, language="text")
            rows = []
            for parameter in command.get_params(sub):
                record = parameter.get_help_record(sub)
                if record is None:
                    continue
                label, text = record
                kind = parameter.param_type_name  # "argument" or "option"
                if not text.strip():
                    logger.warning(
                        "cli reference: %s %s of %r has no help text",
                        kind,
                        label,
                        name,
                        location=(self.env.docname, self.lineno),
                    )
                rows.append((label, kind, " ".join(text.split())))
            section += _parameter_table(rows)
            result.append(section)
        return result


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the ``cli-reference`` directive."""
    app.add_directive("cli-reference", CliReference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
