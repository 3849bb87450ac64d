"""Refresh the command outputs quoted in README.md and the pages of docs/.

Each block in the README written as

    <!-- output: fem-impact run axial-rigid -->
    ```text
    ...
    ```

is replaced by what that command prints now, so the README's figures always come from
running the code. A block written as `<!-- output-md: COMMAND -->` … `<!-- end output -->`
takes the command's output as Markdown (tables). Run from the repository root:

    python tools/readme_outputs.py                     # every block of README.md and docs/*.md
    python tools/readme_outputs.py SUBSTRING ...       # only the blocks whose command contains one
    python tools/readme_outputs.py --file docs/x.md    # one file (repeatable), all or SUBSTRING's
    python tools/readme_outputs.py --list              # the files and commands, running nothing

The outputs go into each file as it is when its commands have ended, so a page edited
while a benchmark runs keeps the edit.
"""

import argparse
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

BLOCK = re.compile(r"(<!-- output: (?P<cmd>.+?) -->\n```text\n)(?P<body>.*?)(```)"
                   r"|(<!-- output-md: (?P<mdcmd>.+?) -->\n)(?P<mdbody>.*?)(<!-- end output -->)", re.S)


def _checkout_env() -> dict:
    """The environment with this checkout first on PYTHONPATH: `python tools/x.py` puts
    tools/ on sys.path, not the checkout, and would import an installed fem_impact."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [os.getcwd(), env.get("PYTHONPATH")]))
    return env


def outputs(text: str, only=()) -> dict:
    """{command: what it prints now} of the blocks of `text` (those whose command contains
    one of `only`), each command run once."""
    out = {}
    for command in commands(text):
        if command in out or (only and not any(part in command for part in only)):
            continue
        print(f"running: {command}", file=sys.stderr, flush=True)
        argv = shlex.split(command)
        if argv[0] == "fem-impact":
            argv = [sys.executable, "-m", "fem_impact.cli"] + argv[1:]
        elif argv[0] == "python":
            argv = [sys.executable] + argv[1:]
        out[command] = subprocess.run(argv, capture_output=True, text=True, check=True,
                                      env=_checkout_env()).stdout
    return out


def substitute(text: str, outs: dict) -> str:
    """`text` with the body of each block whose command is in `outs` replaced by its output."""
    def body(match):
        md = match["mdcmd"] is not None
        command = match["mdcmd"] if md else match["cmd"]
        if command not in outs:
            return match.group(0)
        out = outs[command]
        if md:
            return match.group(5) + out + ("" if out.endswith("\n") else "\n") + match.group(8)
        return match.group(1) + out + match.group(4)
    return BLOCK.sub(body, text)


def quoted_files(root: Path = Path(".")) -> list:
    """README.md and the Markdown pages of docs/ (outside its build folder)."""
    return [root / "README.md"] + sorted(p for p in (root / "docs").glob("*.md"))


def commands(text: str) -> list:
    """The commands of the output blocks in `text`, in order."""
    return [m["mdcmd"] if m["mdcmd"] is not None else m["cmd"] for m in BLOCK.finditer(text)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("only", nargs="*", metavar="SUBSTRING")
    parser.add_argument("--file", action="append", type=Path, help="only this file (repeatable)")
    parser.add_argument("--list", action="store_true", help="list the blocks, run nothing")
    args = parser.parse_args(argv)
    for path in args.file or quoted_files():
        text = path.read_text(encoding="utf-8")
        if args.list:
            for command in commands(text):
                print(f"{path}: {command}")
            continue
        outs = outputs(text, tuple(args.only))
        # the file as it is now: the commands take minutes, and edits made meanwhile stay
        now = path.read_text(encoding="utf-8")
        new = substitute(now, outs)
        if new != now:
            path.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
