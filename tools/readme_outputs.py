"""Refresh the command outputs quoted in README.md.

Each block in the README written as

    <!-- output: fem-impact run axial-rigid -->
    ```text
    ...
    ```

is replaced by what that command prints now, so the README's figures always come from
running the code. Run from the repository root: `python tools/readme_outputs.py`.
"""

import re
import shlex
import subprocess
import sys
from pathlib import Path

BLOCK = re.compile(r"(<!-- output: (?P<cmd>.+?) -->\n```text\n)(?P<body>.*?)(```)", re.S)


def refresh(text: str) -> str:
    def run(match):
        argv = shlex.split(match["cmd"])
        if argv[0] == "fem-impact":
            argv = [sys.executable, "-m", "fem_impact.cli"] + argv[1:]
        elif argv[0] == "python":
            argv = [sys.executable] + argv[1:]
        out = subprocess.run(argv, capture_output=True, text=True, check=True).stdout
        return match.group(1) + out + match.group(4)
    return BLOCK.sub(run, text)


if __name__ == "__main__":
    path = Path("README.md")
    path.write_text(refresh(path.read_text()))
