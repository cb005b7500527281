"""The check of the test drivers in tests/scripts/: a failed check prints one line and is kept
in `failures`, and the driver goes on (its exit status says whether any failed)."""

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print(f"FAIL {message}")
    return condition


# ---- what the drivers of the figure scripts share ----

import os  # noqa: E402
import subprocess  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, **kw)


def listing(folder):
    """Every file under folder, as paths relative to it, sorted."""
    return sorted(os.path.relpath(os.path.join(d, f), folder)
                  for d, _, files in os.walk(folder) for f in files)


def is_complete_png(path):
    """A whole PNG: the signature, IHDR first and IEND last (False for a missing file)."""
    if not os.path.isfile(path):
        return False
    with open(path, "rb") as fh:
        data = fh.read()
    return (len(data) > 64 and data.startswith(PNG_SIGNATURE) and data[12:16] == b"IHDR"
            and data[-8:-4] == b"IEND")
