#!/usr/bin/env python3
"""The library speaks no command line: no string literal under lib/ (the CLI layer lib/cli
apart) names a flag ("--x") or an exit status number; a message that tells the user which
setting to change names it with io::option("key"), spelled by the running tool."""
import os
import re
import sys

root = os.path.join(os.environ["SRC"], "lib")
literal = re.compile(r'"(?:[^"\\\n]|\\.)*"')
line_comment = re.compile(r"//.*$")
flag = re.compile(r"(^|[^A-Za-z0-9-])--[a-z]")
exit_status = re.compile(r"\b(exit|status|code) ?(64|65|66|70|74)\b")
bad = []
for folder, _, files in os.walk(root):
    if os.path.relpath(folder, root).split(os.sep)[0] == "cli":
        continue
    for name in files:
        if not name.endswith((".cpp", ".hpp")):
            continue
        path = os.path.join(folder, name)
        for number, line in enumerate(open(path, encoding="utf-8"), 1):
            code = line_comment.sub("", line) if '"' not in line else line
            for m in literal.finditer(code):
                text = m.group(0)
                if flag.search(text) or exit_status.search(text):
                    bad.append(f"{os.path.relpath(path, os.environ['SRC'])}:{number}: {text}")
if bad:
    print("library strings that name a flag or an exit status:\n" + "\n".join(bad))
    sys.exit(1)
print("lib/ names no flag and no exit status in its strings")
