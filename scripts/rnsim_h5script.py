"""What the figure scripts (plot_run.py, sweep_report.py) share: one-line errors, HDF5 strings,
opening a results file, and the way they end on signals and closed pipes.

Imported from the scripts' own folder (Python puts it first on sys.path); /usr/bin/python3.
"""
import argparse
import os
import signal
import sys

import h5py
import numpy as np


class BadFile(Exception):
    """The file cannot be read as the script needs: one line on stderr, exit status 2."""


def parser_class(prog):
    """An ArgumentParser whose errors are one line ("PROG: message (see --help)"), exit 2."""
    class Parser(argparse.ArgumentParser):
        def error(self, message):  # one line, not argparse's usage block
            sys.stderr.write(f"{prog}: {message} (see --help)\n")
            sys.exit(2)
    return Parser


def one_line(err):
    return " ".join(str(err).split())


def text(value, errors="strict"):
    """An HDF5 string (attribute or scalar dataset value, str or bytes) as str; bytes decoded
    as UTF-8 with `errors` (strict: invalid bytes raise UnicodeDecodeError)."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    return value.decode("utf-8", errors) if isinstance(value, bytes) else str(value)


def load_hdf5(path, load_open, not_hdf5, unreadable):
    """load_open(the open file) for an existing HDF5 file at path; BadFile otherwise, with
    not_hdf5 for a file that is not HDF5 and "cannot be read as UNREADABLE (...)" when load_open
    fails on what the file holds."""
    if not os.path.exists(path):
        raise BadFile("no such file")
    if os.path.isdir(path):
        raise BadFile("is a directory, not a file")
    try:
        if not h5py.is_hdf5(path):
            raise BadFile(not_hdf5)
        f = h5py.File(path, "r")
    except OSError as err:
        raise BadFile(f"cannot open as HDF5 ({one_line(err)})") from None
    with f:
        try:
            return load_open(f)
        except (OSError, KeyError, ValueError, TypeError, RuntimeError, UnicodeDecodeError) as err:
            raise BadFile(f"cannot be read as {unreadable} ({one_line(err)})") from None


def run_main(main):
    """sys.exit(main(argv)): SIGTERM / SIGHUP end it through main's own cleanup (its finally
    blocks: no temporary file left), Ctrl-C with 130, a closed stdout (| head) with 141."""
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, lambda signum, frame: sys.exit(128 + signum))
    try:
        sys.exit(main(sys.argv[1:]))
    except KeyboardInterrupt:
        sys.exit(130)
    except BrokenPipeError:  # stdout closed early: the files are written
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(141)
