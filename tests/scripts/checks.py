"""The check of the test drivers in tests/scripts/: a failed check prints one line and is kept
in `failures`, and the driver goes on (its exit status says whether any failed)."""

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print(f"FAIL {message}")
    return condition
