"""Every command's --help shows examples, and every example it shows parses: the help cannot go
stale without a failing test."""

import re
import shlex

import pytest

from posekit.cli import COMMANDS, main, parser

HELP = [[], *[[name] for name in COMMANDS], ["study", "p3p"],
        *[["estimate", method] for method in ("pnp", "pnp-ransac", "p3p", "rigid3d", "rigid2d", "icp")]]


def _help(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as exit_:
        main([*argv, "--help"])
    assert exit_.value.code == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("argv", HELP, ids=lambda a: " ".join(a) or "posekit")
def test_help_shows_examples_that_parse(capsys, argv):
    text = _help(capsys, argv)
    parts = re.split(r"^examples[^\n]*:$", text, maxsplit=1, flags=re.M)
    assert len(parts) == 2, f"no examples in the help of {argv}"
    examples = [line.split("  ")[1] if line.startswith("  ") else line for line in parts[1].splitlines()]
    commands = [shlex.split(e.strip())[1:] for e in examples if e.strip().startswith("posekit ")]
    assert commands, f"no example command in the help of {argv}"
    for words in commands:
        parser().parse_args(words)  # argparse exits (status 2) on an example that does not parse

