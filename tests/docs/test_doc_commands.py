"""The commands of the documentation run as tests, so that a doc that goes stale fails CI.

Every command line in the ```sh and ```console blocks of README.md, docs/getting-started.md
and docs/tutorials/*.md is collected (console: the lines after ``$ ``, the lines below them
being its printed output; sh: every line, ``#`` comments dropped).  Each ``cranktrain``
command must parse with the real command line parser and each ``make`` target must exist
(fast, default suite).  The cheap commands (:data:`FAST`, without ``--plot``) then run for real, in the order of
their document, in one scratch folder per document (default suite); every command, the
expensive ones included (meshing, modes, reductions, whole runs), runs behind ``-m slow``.  A
command whose printed output starts with ``cranktrain X: error:`` must fail with that
message.  Any other shell command in a doc block fails the test until this module handles it.
"""

from __future__ import annotations

import contextlib
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest

from cranktrain.cli.main import build_parser, main

ROOT = Path(__file__).parents[2]
DOCS = [
    "README.md",
    "docs/getting-started.md",
    # in this order: the durability tutorial works on the modes tutorial's files
    "docs/tutorials/modes-and-reduction.md",
    "docs/tutorials/durability.md",
    "docs/tutorials/rigid-analysis.md",
    "docs/tutorials/torsion.md",
    "docs/tutorials/opposed-piston-design.md",
]
#: Tutorials that share one scratch folder (a later one reads the earlier one's files).
SHARED = {"docs/tutorials/durability.md": "docs/tutorials/modes-and-reduction.md"}
#: Subcommands cheap enough for the default suite (no meshing, no FE, no sweeps on Dask).
FAST = {"--help", "example", "check", "rigid", "torsion", "m53", "sn-fit", "balance-shaft"}
#: Options whose value is a file or folder the command writes.
OUTPUTS = {"-o", "--output", "--vtu", "--plot", "--export-dmig", "--export-mtx", "--export-vtu"}


@dataclass
class Command:
    doc: str
    line: int
    words: list[str]
    error: str | None = None  # the error message the doc shows, if it shows one
    stdout: str | None = None  # the file of a trailing ``> FILE``
    shown: tuple[str, ...] = ()  # the output the doc shows below it

    @property
    def name(self) -> str:
        return f"{self.doc}:{self.line}: {' '.join(self.words)}"

    @property
    def argv(self) -> list[str]:
        return self.words[1:]

    def outputs(self) -> set[str]:
        out = {self.stdout} if self.stdout else set()
        out |= {b for a, b in zip(self.words, self.words[1:], strict=False) if a in OUTPUTS}
        return {p.rstrip("/") for p in out}


def _blocks(text: str):
    """(language, first line number, lines) of every fenced block."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = re.match(r"^```(\w*)", lines[i])
        if m:
            start, body = i + 2, []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            yield m.group(1), start, body
        i += 1


def _command(doc: str, line: int, text: str) -> Command:
    words = shlex.split(text, comments=True)
    stdout = None
    if ">" in words:
        k = words.index(">")
        words, stdout = words[:k], words[k + 1]
    if words and words[0] == ".venv/bin/cranktrain":
        words[0] = "cranktrain"
    return Command(doc, line, words, stdout=stdout)


def doc_commands(doc: str) -> list[Command]:
    commands = []
    for lang, start, body in _blocks((ROOT / doc).read_text()):
        if lang == "sh":
            commands += [
                _command(doc, start + k, t) for k, t in enumerate(body) if shlex.split(t, True)
            ]
        elif lang == "console":
            for k, t in enumerate(body):
                if t.startswith("$ "):
                    cmd = _command(doc, start + k, t[2:])
                    rest = body[k + 1 :]
                    end = next((j for j, r in enumerate(rest) if r.startswith("$ ")), len(rest))
                    cmd.shown = tuple(rest[:end])
                    if cmd.shown and re.match(r"^cranktrain [\w-]+: error: ", cmd.shown[0]):
                        cmd.error = cmd.shown[0].split(": error: ", 1)[1]
                    commands.append(cmd)
    return commands


ALL = [c for doc in DOCS for c in doc_commands(doc)]


def test_the_documents_have_commands():
    assert {c.doc for c in ALL} == set(DOCS)


@pytest.mark.parametrize("cmd", ALL, ids=lambda c: c.name)
def test_doc_command_is_known_and_parses(cmd, capsys):
    """Every command is a cranktrain command that the parser accepts (subcommand, options,
    choices), a make target of the Makefile, or ``ls``."""
    if cmd.words[0] == "make":
        targets = re.findall(r"^([\w-]+):", (ROOT / "Makefile").read_text(), re.M)
        assert cmd.words[1] in targets
        return
    if cmd.words[0] == "ls":
        return
    assert cmd.words[0] == "cranktrain", f"a shell command this test does not handle: {cmd.name}"
    if cmd.argv == ["--help"]:
        return
    build_parser().parse_args(cmd.argv)  # SystemExit (exit status 2) on a stale option


def _run(cmd: Command, folder: Path, capsys) -> None:
    if cmd.words[0] == "make":
        return  # `make run` is `cranktrain run three-cylinder`, run by the golden tests
    assert cmd.words[0] in ("ls", "cranktrain"), f"not handled: {cmd.name}"
    if cmd.words[0] == "ls":  # the files the doc lists are there
        listed = {p.name for p in (folder / cmd.words[1]).iterdir()}
        shown = {name for line in cmd.shown for name in line.split()}
        assert shown <= listed, f"{cmd.name}: not written: {sorted(shown - listed)}"
        return
    with contextlib.ExitStack() as stack:
        stack.enter_context(contextlib.chdir(folder))
        if cmd.stdout:
            fh = stack.enter_context(open(folder / cmd.stdout, "w"))
            stack.enter_context(contextlib.redirect_stdout(fh))
        try:
            status = main([*cmd.argv, *(["-q"] if _quiet(cmd) else [])])
        except SystemExit as exc:  # --help
            status = exc.code
    err = capsys.readouterr().err
    if cmd.error is not None:
        assert status == 2 and cmd.error in err, f"{cmd.name}: expected the error {cmd.error!r}"
    else:
        assert status == 0, f"{cmd.name}: exit status {status}: {err.strip()[-500:]}"


def _quiet(cmd: Command) -> bool:
    """Whether the subcommand has ``-q`` (less output to capture)."""
    sub = build_parser()._subparsers._group_actions[0].choices.get(cmd.argv[0])
    return sub is not None and any("-q" in a.option_strings for a in sub._actions)


def _fast_commands(doc: str) -> list[Command]:
    """The doc's cheap commands, less those reading what an expensive one writes."""
    slow_outputs: set[str] = set()
    fast = []
    for cmd in doc_commands(SHARED.get(doc, doc)) + (doc_commands(doc) if doc in SHARED else []):
        cheap = (
            cmd.words[0] == "cranktrain"
            and cmd.argv[0] in FAST
            and "--plot" not in cmd.argv  # figures take seconds each: -m slow
            and not any(w.rstrip("/") in slow_outputs for w in cmd.argv)
        )
        if cheap and cmd.doc == doc:
            fast.append(cmd)
        elif not cheap:
            slow_outputs |= cmd.outputs()
    return fast


@pytest.mark.parametrize("doc", DOCS)
def test_doc_fast_commands_run(doc, tmp_path, capsys):
    (tmp_path / "src").symlink_to(ROOT / "src")  # docs name the bundled files by repo path
    cmds = _fast_commands(doc)
    if doc in SHARED:  # the earlier tutorial's cheap commands make the files this one reads
        for cmd in _fast_commands(SHARED[doc]):
            _run(cmd, tmp_path, capsys)
    for cmd in cmds:
        _run(cmd, tmp_path, capsys)


@pytest.mark.slow  # every command of a doc; the default suite runs the cheap ones above
@pytest.mark.parametrize("doc", DOCS)
def test_doc_all_commands_run(doc, tmp_path, capsys):
    (tmp_path / "src").symlink_to(ROOT / "src")
    before = doc_commands(SHARED[doc]) if doc in SHARED else []  # the files this doc reads
    for cmd in before + doc_commands(doc):
        _run(cmd, tmp_path, capsys)
