"""Refresh the command outputs quoted in README.md.

Each block in the README written as

    <!-- output: fem-impact run axial-rigid -->
    ```text
    ...
    ```

is replaced by what that command prints now, so the README's figures always come from
running the code. A block written as `<!-- output-md: COMMAND -->` … `<!-- end output -->`
takes the command's output as Markdown (tables). Run from the repository root: `python tools/readme_outputs.py`.
"""

import re
import shlex
import subprocess
import sys
from pathlib import Path

BLOCK = re.compile(r"(<!-- output: (?P<cmd>.+?) -->\n```text\n)(?P<body>.*?)(```)"
                   r"|(<!-- output-md: (?P<mdcmd>.+?) -->\n)(?P<mdbody>.*?)(<!-- end output -->)", re.S)


def refresh(text: str, only=()) -> str:
    """`text` with every output block refreshed (or those whose command contains one of `only`)."""
    def run(match):
        md = match["mdcmd"] is not None
        command = match["mdcmd"] if md else match["cmd"]
        if only and not any(part in command for part in only):
            return match.group(0)
        print(f"running: {command}", file=sys.stderr, flush=True)
        argv = shlex.split(command)
        if argv[0] == "fem-impact":
            argv = [sys.executable, "-m", "fem_impact.cli"] + argv[1:]
        elif argv[0] == "python":
            argv = [sys.executable] + argv[1:]
        out = subprocess.run(argv, capture_output=True, text=True, check=True).stdout
        if md:
            return match.group(5) + out + ("" if out.endswith("\n") else "\n") + match.group(8)
        return match.group(1) + out + match.group(4)
    return BLOCK.sub(run, text)


if __name__ == "__main__":
    # python tools/readme_outputs.py [SUBSTRING ...]: only the blocks whose command contains one
    path = Path("README.md")
    path.write_text(refresh(path.read_text(), tuple(sys.argv[1:])))
