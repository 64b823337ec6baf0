"""Options files (issue 25, items 8 and 12): what PETSc's reader would reject with a multi-line
traceback, or a segfault for a file that includes itself, is refused before PETSc starts with
one line naming the file and the line, on 1 and 2 ranks; a sound file with '#' comments, tabs
and CRLF line ends is read as written."""
import json
import os
import subprocess
import tempfile

from lamina_test import ENV, check, command, finish

with tempfile.TemporaryDirectory() as tmp:
    def write(name, data):
        path = os.path.join(tmp, name)
        with open(path, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())
        return path

    a, b = os.path.join(tmp, "a.opts"), os.path.join(tmp, "b.opts")
    write("a.opts", f"-mx 8\n-options_file {b}\n")
    write("b.opts", f"-options_file {a}\n")
    cases = {
        "includes itself": (write("self.opts", f"-scene fold\n-options_file {os.path.join(tmp, 'self.opts')}\n"), ["self.opts", "includes itself"]),
        "include loop": (a, ["a.opts", "includes itself"]),
        "byte-order mark": (write("bom.opts", b"\xef\xbb\xbf-scene fold\n"), ["bom.opts", "line 1", "byte-order mark"]),
        "% comment": (write("pct.opts", "-scene fold\n% a comment\n"), ["pct.opts", "line 2", "not an option"]),
        "two options on a line": (write("two.opts", "-scene fold -mx 8\n"), ["two.opts", "line 1", "two options"]),
        "extra token": (write("extra.opts", "-scene fold\n-mx 8 16\n"), ["extra.opts", "line 2", "'16'"]),
    }
    for ranks in (1, 2):
        for name, (path, words) in cases.items():
            p = subprocess.run(command(["-options_file", path, "-output_every", 0, "-max_steps", 0], ranks), env=ENV, capture_output=True, text=True,
                               timeout=60)
            text = p.stdout + p.stderr
            errors = [l for l in text.splitlines() if "lamina: error:" in l]
            check(p.returncode != 0 and len(errors) == 1 and all(w in errors[0] for w in words) and "PETSC ERROR" not in text,
                  f"{ranks} rank(s), {name}: {errors}")
    good = write("good.opts", "# case\r\n-scene\tfold\r\n-mx 8   # elements in x\r\n\r\n-my 4\r\n")
    summary = os.path.join(tmp, "s.json")
    p = subprocess.run(command(["-options_file", good, "-output_every", 0, "-max_steps", 0, "-summary", summary], 2), env=ENV, capture_output=True,
                       text=True, timeout=60)
    s = json.load(open(summary)) if os.path.exists(summary) else {}
    check(p.returncode == 0 and s.get("mx") == 8 and s.get("my") == 4, f"comments, tabs and CRLF: read as written (mx {s.get('mx')}, my {s.get('my')})")
finish()
