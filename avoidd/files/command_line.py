"""What users type: option values that start with a minus sign, which argparse takes for options.

argparse reads a token that starts with ``-`` as an option unless it looks like a plain negative
number (``-3``, ``-0.5``), so ``--origin -35.36,149.16`` (a southern latitude: ArduPilot's default
simulator home), ``--start-s -1e-3`` or ``--origin -.5,-3`` were refused with "expected one
argument". `join_negative_values` joins such a value to its option, exactly as the ``=`` spelling
(``--origin=-35.36,149.16``) does; `value_options` lists the options of a parser, its subcommands'
included, that take one value, so that both command lines (``avoidd``, ``sim-bridge``) treat every
such option alike. No option of ours is spelled like a number, so a token such as ``-35.36,149.16``
after one of them can only be its value.

>>> join_negative_values(["replay", "f.tlog", "--origin", "-35.36,149.16", "--quiet"], ("--origin",))
['replay', 'f.tlog', '--origin=-35.36,149.16', '--quiet']
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence


def value_options(parser: argparse.ArgumentParser) -> tuple[str, ...]:
    """The long and short option strings, in `parser` and its subcommands, that take exactly one value.

    An option string that is a flag (no value) in any of them is left out.
    """
    takes: set[str] = set()
    flags: set[str] = set()
    for p in _parsers(parser):
        for action in p._actions:
            if action.option_strings:
                (takes if action.nargs in (None, 1) else flags).update(action.option_strings)
    return tuple(sorted(takes - flags))


def _parsers(parser: argparse.ArgumentParser) -> Iterable[argparse.ArgumentParser]:
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in dict.fromkeys(action.choices.values()):
                yield from _parsers(sub)


def join_negative_values(argv: Sequence[str], options: Sequence[str]) -> list[str]:
    """``OPTION -VALUE`` as ``OPTION=-VALUE`` for each of `options` and a value that starts with ``-`` and a
    digit or a point (a negative number, or a list of them such as ``LAT,LON``); every other token as it is."""
    out: list[str] = []
    wanted = set(options)
    i = 0
    while i < len(argv):
        a = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else ""
        if a in wanted and len(nxt) > 1 and nxt[0] == "-" and (nxt[1].isdigit() or nxt[1] == "."):
            out.append(f"{a}={nxt}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out
