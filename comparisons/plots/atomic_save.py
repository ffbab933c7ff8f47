# SPDX-License-Identifier: BSD-3-Clause
"""Whole-or-nothing figure files for the dlm plot scripts.

A figure is rendered to a temporary file beside its target and renamed onto it (os.replace,
atomic within one file system), so an interrupted or failed script never leaves a truncated
PNG that looks like a result. The file gets the mode an ordinary open() would give it (0666
minus the umask), not mkstemp's private 0600.
"""
import os
import tempfile


def save_figure(fig, path, **savefig_args):
    """fig.savefig(path, **savefig_args), through a temporary file and a rename."""
    directory = os.path.dirname(os.path.abspath(path))
    base, ext = os.path.splitext(os.path.basename(path))
    fd, temp = tempfile.mkstemp(prefix=f".{base}.", suffix=f".partial{ext}", dir=directory)
    os.close(fd)
    umask = os.umask(0)  # read it: os.umask has no getter
    os.umask(umask)
    os.chmod(temp, 0o666 & ~umask)
    try:
        fig.savefig(temp, format=ext.lstrip(".") or None, **savefig_args)
        os.replace(temp, path)
    except BaseException:
        if os.path.exists(temp):
            os.remove(temp)
        raise
