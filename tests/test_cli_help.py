"""The ``--help`` texts of every ``missions`` command follow one style (issue 23 §3),
checked on the real output of ``python -m missions <cmd> --help`` (subprocesses):

- every help text starts lower case and has no final period;
- every option that takes a value ends with ``(default: X)`` or ``(required)``;
- a value with units names them: a TIME or LENGTH by an example with its unit
  (``e.g. "10 min"``), a SECONDS value by "in s".

Source: the project's CLI style (missions/cli.py ``_parser``), argparse's help layout
(options indented by 2, wrapped help by 24, ``COLUMNS`` fixes the width).  The style
checker is itself tested on a help text that breaks each rule."""

import os
import re
import subprocess
import sys

import pytest

from missions.studies import accuracy, effects

ENV = {**os.environ, "COLUMNS": "100"}
#: Metavars of values with units, and the pattern their help must contain.
UNITS = {"TIME": r'e\.g\. "\d[\d.]* [a-z]+"', "LENGTH": r'e\.g\. "\d[\d.]* [a-z]+"',
         "SECONDS": r"\bin s\b"}


def helps(*commands):
    """{command: its --help output}, the subprocesses run side by side."""
    procs = {c: subprocess.Popen([sys.executable, "-m", "missions", *c.split(), "--help"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
             for c in commands}
    out = {}
    for command, proc in procs.items():
        stdout, stderr = proc.communicate(timeout=120)
        assert proc.returncode == 0, (command, stderr)
        out[command] = stdout
    return out


def entries(text, section):
    """[(invocation, help)] of the argparse help ``section`` ("options:" ...) in ``text``."""
    found, inside = [], False
    for line in text.splitlines():
        if not line.startswith(" "):
            inside = line == section
            continue
        if not inside:
            continue
        if re.match(r"^ {2}\S", line):
            invocation, _, help_text = line.strip().partition("  ")
            found.append([invocation, help_text.strip()])
        elif found:
            found[-1][1] = f"{found[-1][1]} {line.strip()}".strip()
    return [tuple(e) for e in found]


def violations(invocation, help_text):
    """The style rules the entry breaks (module docstring), as short phrases."""
    problems = []
    if not help_text:
        return ["no help"]
    if not help_text[0].islower():
        problems.append("not lower case")
    if help_text.endswith("."):
        problems.append("final period")
    metavars = [part.split(" ", 1)[1] for part in invocation.split(", ") if " " in part]
    if metavars and not re.search(r"\((default: .+|required)\)$", help_text):
        problems.append("no default")
    if metavars and metavars[0] in UNITS and not re.search(UNITS[metavars[0]], help_text):
        problems.append("no units")
    return problems


def subcommands(top):
    """[(name, help)] of the COMMAND list of ``missions --help`` (indented by 4)."""
    return re.findall(r"^ {4}([a-z]+) {2,}(\S.*)$", top, flags=re.MULTILINE)


@pytest.fixture(scope="module")
def texts():
    top = helps("")[""]
    return {"": top, **helps(*(name for name, _ in subcommands(top)))}


def test_every_command_is_checked(texts):
    assert set(texts) == {"", "list", "show", "check", "doctor", "run", "accuracy", "effects",
                          "report", "export", "sweep"}


def test_every_option_line_follows_the_style(texts):
    checked = 0
    for name, help_text in subcommands(texts[""]):
        assert violations(name, help_text) == [], (name, help_text)
    for command, text in texts.items():
        # the top level's positional is the COMMAND list, checked above
        for section in ("options:", "positional arguments:") if command else ("options:",):
            for invocation, help_text in entries(text, section):
                assert violations(invocation, help_text) == [], (command, invocation, help_text)
                checked += 1
    assert checked >= 45, checked   # every command's -h and its options and positionals


def test_the_defaults_shown_are_the_declared_ones(texts):
    options = {inv: h for c in ("effects", "accuracy") for inv, h in entries(texts[c], "options:")}
    assert options["--repeats N"].endswith(f"(default: {effects.REPEATS})")
    assert options["--budget SECONDS"].endswith(
        f"(default: {accuracy.BUDGET:g}, with --quick {accuracy.QUICK_BUDGET:g})")
    export = dict(entries(texts["export"], "options:"))
    assert export["--vtk DIR"].endswith("(required)")


def test_the_checker_finds_each_broken_rule():
    text = ("usage: x\n\noptions:\n  --a TIME    Simulate the first TIME.\n"
            "  --b N       a count\n  --c LENGTH  a length, e.g. \"1 mm\" (default: none)\n"
            "  --quiet     no output\n  --long-option-name LENGTH\n"
            "                        a length\n                        (required)\n")
    found = {inv: violations(inv, h) for inv, h in entries(text, "options:")}
    assert found == {"--a TIME": ["not lower case", "final period", "no default", "no units"],
                     "--b N": ["no default"], "--c LENGTH": [], "--quiet": [],
                     "--long-option-name LENGTH": ["no units"]}
